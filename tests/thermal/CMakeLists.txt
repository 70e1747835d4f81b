# Heat-transfer kernels: unit tests and the PFP closed form against an independent quadrature.
add_executable(test_thermal test_main.cpp test_heat_laws.cpp test_pfp_quadrature.cpp)
target_link_libraries(test_thermal PRIVATE pyrobed::thermal Catch2::Catch2 pyrobed_warnings)
add_test(NAME thermal_unit COMMAND test_thermal "[unit]")
# The quadrature table is generated at test time from pfp_reference.py (about 1 s), so the
# reference can never be stale against the script and no stored table can drift.
set(PYROBED_PFP_TABLE ${CMAKE_CURRENT_BINARY_DIR}/pfp_reference.txt)
add_test(NAME thermal_pfp_reference COMMAND /usr/bin/python3
  ${CMAKE_CURRENT_SOURCE_DIR}/pfp_reference.py ${PYROBED_PFP_TABLE})
set_tests_properties(thermal_pfp_reference PROPERTIES FIXTURES_SETUP thermal_pfp_table)
add_test(NAME thermal_pfp_quadrature COMMAND test_thermal "[pfp_quadrature]")
set_tests_properties(thermal_pfp_quadrature PROPERTIES FIXTURES_REQUIRED thermal_pfp_table
  ENVIRONMENT "PYROBED_PFP_TABLE=${PYROBED_PFP_TABLE}")
