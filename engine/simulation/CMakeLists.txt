add_library(pyrobed_simulation
  case_schema.cpp
  simulation.cpp
  case_check.cpp
  scene.cpp)
add_library(pyrobed::simulation ALIAS pyrobed_simulation)
target_link_libraries(pyrobed_simulation PUBLIC pyrobed::contact pyrobed::decomposition
  PRIVATE pyrobed_warnings)
