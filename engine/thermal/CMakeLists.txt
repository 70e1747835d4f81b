add_library(pyrobed_thermal
  particle_fields.cpp
  conduction.cpp
  temperature.cpp)
add_library(pyrobed::thermal ALIAS pyrobed_thermal)
# The laws (heat_laws) depend on base only; conduction and the temperature step work on the
# particle store and the Verlet list.
target_link_libraries(pyrobed_thermal PUBLIC pyrobed::base pyrobed::particles
  PRIVATE pyrobed_warnings)
