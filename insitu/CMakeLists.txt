# In-situ analysis: records, transport simulation -> analysis ranks, analysis tasks, result files.
# Depends on base only (plain data in, plain data out); the integrator connects it to the
# simulation. HDF5 must be the MPI flavour (libhdf5-openmpi-dev): the checkpoint module links the
# same library into the same binary, and mixing it with libhdf5_serial breaks at run time.
# FindHDF5 test-compiles C, so C is enabled here (the project itself is C++ only).
enable_language(C)
set(HDF5_PREFER_PARALLEL ON)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "insitu: found a serial HDF5 (${HDF5_C_LIBRARIES}); install "
    "libhdf5-openmpi-dev or point HDF5_C_COMPILER_EXECUTABLE at h5pcc")
endif()

add_library(pyrobed_insitu
  analysis_config.cpp
  analysis_engine.cpp
  analysis_link.cpp
  analysis_server.cpp
  gas_tasks.cpp
  exit_tasks.cpp
  pyrolysis_tasks.cpp
  record.cpp
  residence_tasks.cpp
  record_sender.cpp
  result_file.cpp
  thermal_tasks.cpp
  window.cpp
  window_tasks.cpp
  wire.cpp)
add_library(pyrobed::insitu ALIAS pyrobed_insitu)
target_include_directories(pyrobed_insitu PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(pyrobed_insitu SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(pyrobed_insitu PRIVATE ${HDF5_C_DEFINITIONS})
target_link_libraries(pyrobed_insitu PUBLIC pyrobed::base MPI::MPI_CXX
  PRIVATE ${HDF5_C_LIBRARIES} pyrobed_warnings)
