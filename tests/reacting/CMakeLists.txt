# Reacting particles through the engine (chemistry wired into the step), at 1-4 ranks.
add_executable(test_reacting ../support/mpi_main.cpp test_reacting.cpp)
target_include_directories(test_reacting PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_reacting PRIVATE pyrobed::simulation pyrobed::service pyrobed::checkpoint
  Catch2::Catch2 pyrobed_warnings)
add_test(NAME reacting_verification COMMAND test_reacting "[verification],[unit]")
set_tests_properties(reacting_verification PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}")
pyrobed_mpi_tests(reacting test_reacting "[mpi]")
target_compile_definitions(test_reacting PRIVATE PYROBED_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
