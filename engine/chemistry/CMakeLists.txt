add_library(pyrobed_chemistry kinetics.cpp particle_fields.cpp reactions.cpp)
add_library(pyrobed::chemistry ALIAS pyrobed_chemistry)
# Pure kernels (kinetics, shrinkage: base only); the particle fields and the reaction step of
# the engine work on the particle store; the heat capacity of a particle is thermal's kernel.
target_link_libraries(pyrobed_chemistry PUBLIC pyrobed::base pyrobed::particles pyrobed::thermal
  PRIVATE pyrobed_warnings)
