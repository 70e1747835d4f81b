# grid/ and fluid/ pressure-solver tests: one executable, [unit] and [mpi] cases, run at 1-4
# ranks (every test case runs on every rank).
add_executable(test_grid
  ../support/mpi_main.cpp
  test_grid_decomposition.cpp
  test_halo.cpp
  test_redistribute.cpp
  test_pressure_solver.cpp)
target_include_directories(test_grid PRIVATE ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_grid PRIVATE pyrobed::fluid pyrobed::grid Catch2::Catch2 pyrobed_warnings)

foreach(np 1 2 3 4)
  add_test(NAME grid_np${np}
    COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np}
      $<TARGET_FILE:test_grid> "~[pressure]")
  set_tests_properties(grid_np${np} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
    LABELS "mpi;grid" TIMEOUT 120)
  add_test(NAME pressure_np${np}
    COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np}
      $<TARGET_FILE:test_grid> "[pressure]")
  set_tests_properties(pressure_np${np} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
    LABELS "mpi;grid" TIMEOUT 300)
endforeach()
