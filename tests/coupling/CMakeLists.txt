add_executable(test_coupling
  test_main.cpp
  test_dpvm.cpp
  test_deposition.cpp
  test_drag.cpp
  test_reference_velocities.cpp)
target_link_libraries(test_coupling PRIVATE pyrobed::coupling Catch2::Catch2 pyrobed_warnings)
add_test(NAME coupling_unit COMMAND test_coupling "[unit]")

# The coupling of one fluid step over grid fields, at 1-4 ranks.
add_executable(test_coupling_mpi ../support/mpi_main.cpp test_particle_gas.cpp
  test_mixture_coupling.cpp)
target_include_directories(test_coupling_mpi PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_coupling_mpi PRIVATE pyrobed::coupling Catch2::Catch2 pyrobed_warnings)
pyrobed_mpi_tests(coupling_mpi test_coupling_mpi)
