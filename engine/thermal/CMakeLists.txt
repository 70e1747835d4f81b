add_library(pyrobed_thermal heat_laws.cpp)
add_library(pyrobed::thermal ALIAS pyrobed_thermal)
# Pure heat-transfer kernels (inline in heat_laws.hpp) and their parameter checks; base only.
target_link_libraries(pyrobed_thermal PUBLIC pyrobed::base PRIVATE pyrobed_warnings)
