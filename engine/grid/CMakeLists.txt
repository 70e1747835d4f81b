add_library(pyrobed_grid
  layout.cpp
  field.cpp
  halo.cpp
  redistribute.cpp)
add_library(pyrobed::grid ALIAS pyrobed_grid)
target_link_libraries(pyrobed_grid PUBLIC pyrobed::decomposition PRIVATE pyrobed_warnings)
