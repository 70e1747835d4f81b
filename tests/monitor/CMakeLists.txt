add_executable(test_monitor
  test_main.cpp
  test_monitor.cpp)
target_link_libraries(test_monitor PRIVATE pyrobed::monitor Catch2::Catch2 pyrobed_warnings)
add_test(NAME monitor_unit COMMAND test_monitor WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
