add_executable(test_coupling
  test_main.cpp
  test_dpvm.cpp
  test_deposition.cpp
  test_drag.cpp
  test_reference_velocities.cpp)
target_link_libraries(test_coupling PRIVATE pyrobed::coupling Catch2::Catch2 pyrobed_warnings)
add_test(NAME coupling_unit COMMAND test_coupling "[unit]")
