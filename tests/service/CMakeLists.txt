add_executable(test_service ../support/mpi_main.cpp test_checkpoint_resume.cpp)
target_include_directories(test_service PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(test_service PRIVATE pyrobed::service Catch2::Catch2 pyrobed_warnings)
foreach(np 1 2 3 4)
  add_test(NAME service_np${np}
    COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np}
      $<TARGET_FILE:test_service>)
  set_tests_properties(service_np${np} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS mpi
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
