# engine/base: the agreement on rank-local failures, at 1-4 ranks (a hang fails by TIMEOUT).
add_executable(test_agreed_failure ../support/mpi_main.cpp test_agreed_failure.cpp)
target_link_libraries(test_agreed_failure PRIVATE pyrobed::base Catch2::Catch2 pyrobed_warnings)
pyrobed_mpi_tests(agreed_failure test_agreed_failure)
foreach(np 1 2 3 4)
  set_tests_properties(agreed_failure_np${np} PROPERTIES TIMEOUT 60)
endforeach()
