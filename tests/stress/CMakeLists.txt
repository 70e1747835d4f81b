# Stability stress tests (docs/stability.md): the guards added for the sweeps as Catch2 cases
# ([unit] at 1 rank, [mpi] at 1-4 ranks), and the CI subset of the sweep itself
# (bench/stress/run --ci: each setting's outcome, ran or stopped by the expected guard with exit
# 2 or 3, a message naming step, pair and remedy, a finite emergency checkpoint, never a crash).
add_executable(test_stress ../support/mpi_main.cpp test_stress_guards.cpp)
target_include_directories(test_stress PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_stress PRIVATE pyrobed::simulation Catch2::Catch2 pyrobed_warnings)
add_test(NAME stress_unit COMMAND test_stress "[unit]")
set_tests_properties(stress_unit PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS stress)
pyrobed_mpi_tests(stress test_stress "[mpi]")

add_test(NAME stress_sweep_ci
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/bench/stress/run --ci
    --pyrobed $<TARGET_FILE:pyrobed> --work ${CMAKE_CURRENT_BINARY_DIR}/sweep_ci)
set_tests_properties(stress_sweep_ci PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
  LABELS stress TIMEOUT 300)
