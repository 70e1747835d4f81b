# The coupled CFD-DEM step through Simulation, at 1-4 ranks.
add_executable(test_cfd_dem ../support/mpi_main.cpp test_coupled.cpp)
target_include_directories(test_cfd_dem PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_cfd_dem PRIVATE pyrobed::simulation Catch2::Catch2 pyrobed_warnings)
foreach(np 1 2 3 4)
  add_test(NAME cfd_dem_np${np}
    COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np}
      $<TARGET_FILE:test_cfd_dem>)
  set_tests_properties(cfd_dem_np${np} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS mpi)
endforeach()
