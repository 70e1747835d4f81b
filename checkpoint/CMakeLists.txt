# Checkpoint files: collective HDF5 writer/reader (h5_file), rotation and discovery (rotation).
# HDF5 only in its MPI flavour: the MPI-IO file driver is what makes the writes collective, and
# linking the serial libhdf5 next to MPI would silently give independent, uncoordinated files.
# FindHDF5 probes its wrappers with a C compiler; the project itself is C++ only.
enable_language(C)
set(HDF5_PREFER_PARALLEL ON)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "checkpoint/ needs parallel HDF5 (libhdf5-openmpi-dev); found a serial "
    "HDF5 (${HDF5_LIBRARIES}). Set HDF5_ROOT=/usr/lib/x86_64-linux-gnu/hdf5/openmpi.")
endif()

# One global (non-imported) target so tests/checkpoint can link the same HDF5.
add_library(pyrobed_hdf5 INTERFACE)
target_include_directories(pyrobed_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(pyrobed_hdf5 INTERFACE ${HDF5_DEFINITIONS})
target_link_libraries(pyrobed_hdf5 INTERFACE ${HDF5_LIBRARIES} MPI::MPI_CXX)

add_library(pyrobed_checkpoint
  h5_file.cpp
  mpi_agree.cpp
  rotation.cpp)
add_library(pyrobed::checkpoint ALIAS pyrobed_checkpoint)
target_include_directories(pyrobed_checkpoint PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pyrobed_checkpoint PUBLIC pyrobed::base MPI::MPI_CXX
  PRIVATE pyrobed_hdf5 pyrobed_warnings)
