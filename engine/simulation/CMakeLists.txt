add_library(pyrobed_simulation
  case_schema.cpp
  simulation.cpp
  feeding.cpp
  case_check.cpp
  particle_check.cpp
  scene.cpp
  scene_fields.cpp
  step_tasks.cpp
  gas_phase.cpp)
add_library(pyrobed::simulation ALIAS pyrobed_simulation)
target_link_libraries(pyrobed_simulation PUBLIC pyrobed::contact pyrobed::decomposition
  pyrobed::fluid pyrobed::coupling pyrobed::thermal pyrobed::chemistry
  PRIVATE pyrobed_warnings)
