add_executable(test_config
  test_main.cpp
  test_schema.cpp
  test_case.cpp)
target_link_libraries(test_config PRIVATE pyrobed::simulation Catch2::Catch2 pyrobed_warnings)
# Tests read tests/config/... and docs/case-reference.md relative to the source tree.
target_compile_definitions(test_config PRIVATE PYROBED_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME config COMMAND test_config WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
