# Particle heat transfer through the engine (thermal module, convection), at 1-4 ranks.
add_executable(test_heat ../support/mpi_main.cpp test_heat.cpp)
target_include_directories(test_heat PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_heat PRIVATE pyrobed::simulation Catch2::Catch2 pyrobed_warnings)
add_test(NAME heat_verification COMMAND test_heat "[verification]~[mpi]")
set_tests_properties(heat_verification PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}")
pyrobed_mpi_tests(heat test_heat "[mpi]")
