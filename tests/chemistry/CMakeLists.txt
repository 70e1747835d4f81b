# Pyrolysis kinetics and shrinkage kernels: closed-form verification and unit tests.
add_executable(test_chemistry test_main.cpp test_kinetics.cpp test_shrinkage.cpp)
target_link_libraries(test_chemistry PRIVATE pyrobed::chemistry Catch2::Catch2 pyrobed_warnings)
add_test(NAME chemistry_unit COMMAND test_chemistry "[unit],[verification]")
