# In-situ analysis tests: [unit] (records, config, fixed point; one process) and [mpi]
# (transport, determinism across P and K, back-pressure, state round trip) at 1-4 ranks.
add_executable(test_insitu
  ../support/mpi_main.cpp
  test_records.cpp
  test_analysis.cpp
  test_thermal_tasks.cpp
  test_pyrolysis_tasks.cpp
  test_residence_tasks.cpp)
target_include_directories(test_insitu PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_insitu PRIVATE pyrobed::insitu Catch2::Catch2 pyrobed_warnings)
add_test(NAME insitu_unit COMMAND test_insitu "[unit]")
set_tests_properties(insitu_unit PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}")
# [ranks2]: tests that need an analysis rank (back-pressure, restore on another K) run at 2-4
# ranks only and assert the rank count
foreach(np 1 2 3 4)
  set(filter "[mpi]")
  if(np EQUAL 1)
    set(filter "[mpi]~[ranks2]")
  endif()
  add_test(NAME insitu_mpi_np${np}
    COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np}
      $<TARGET_FILE:test_insitu> "${filter}")
  set_tests_properties(insitu_mpi_np${np} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
    LABELS mpi WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
# analysis.tasks in the case file: errors with positions, the resolved list in `check`, a run
# with two tasks writes exactly their groups
add_test(NAME cli_analysis_tasks_key COMMAND /usr/bin/python3
  ${CMAKE_CURRENT_SOURCE_DIR}/check_tasks_key.py $<TARGET_FILE:pyrobed>
  ${PROJECT_SOURCE_DIR}/cases/demo/demo.toml ${CMAKE_CURRENT_BINARY_DIR}/tasks_key)
set_tests_properties(cli_analysis_tasks_key PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}")
