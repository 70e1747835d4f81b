# Test executables by tag: [unit], [verification], [mpi]; MPI tests run at 1, 2, 3, 4 ranks.
add_subdirectory(config)

set(PYROBED_MPI_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_mpi_yield_when_idle=1")

add_executable(test_dem
  support/mpi_main.cpp
  dem/test_collisions.cpp
  dem/test_granular_gas.cpp
  dem/test_guards.cpp
  dem/test_load_balance.cpp)
target_include_directories(test_dem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_dem PRIVATE pyrobed::simulation Catch2::Catch2 pyrobed_warnings)
add_test(NAME dem_verification COMMAND test_dem "[verification]")
add_test(NAME dem_unit COMMAND test_dem "[unit]")
set_tests_properties(dem_verification dem_unit PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}")

add_executable(test_mpi support/mpi_main.cpp mpi/test_parallel.cpp)
target_include_directories(test_mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_mpi PRIVATE pyrobed::simulation Catch2::Catch2 pyrobed_warnings)
foreach(np 1 2 3 4)
  add_test(NAME mpi_np${np}
    COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np} $<TARGET_FILE:test_mpi>)
  set_tests_properties(mpi_np${np} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS mpi)
endforeach()
