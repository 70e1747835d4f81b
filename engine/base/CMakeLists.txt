add_library(pyrobed_base
  agreed_failure.cpp
  error.cpp
  config.cpp
  log.cpp
  mpi_env.cpp
  signals.cpp
  timer.cpp)
add_library(pyrobed::base ALIAS pyrobed_base)
target_include_directories(pyrobed_base PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(pyrobed_base PUBLIC MPI::MPI_CXX tomlplusplus::tomlplusplus pyrobed_opt
  PRIVATE pyrobed_warnings)
