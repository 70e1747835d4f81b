add_executable(test_monitor
  test_main.cpp
  test_monitor.cpp)
target_link_libraries(test_monitor PRIVATE pyrobed::monitor Catch2::Catch2 pyrobed_warnings)
add_test(NAME monitor_unit COMMAND test_monitor WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# The live status of a fed bed with removal: exits, RTD means and particles per material in
# status.json and on the dashboard (an analysis rank writes the status)
pyrobed_cli_test(cli_status_residence EXIT 0 MATCH "status residence"
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_status_residence.py
    $<TARGET_FILE:pyrobed> ${MPIEXEC_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/status_residence
    ${PROJECT_SOURCE_DIR}/cases/verify/small_bed_feed.toml)
set_tests_properties(cli_status_residence PROPERTIES LABELS mpi)
