add_library(pyrobed_chemistry kinetics.cpp)
add_library(pyrobed::chemistry ALIAS pyrobed_chemistry)
# Pure kernels (kinetics, shrinkage): base only.
target_link_libraries(pyrobed_chemistry PUBLIC pyrobed::base PRIVATE pyrobed_warnings)
