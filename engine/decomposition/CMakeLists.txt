add_library(pyrobed_decomposition
  load_balance.cpp
  decomposition.cpp
  particle_comm.cpp)
add_library(pyrobed::decomposition ALIAS pyrobed_decomposition)
target_link_libraries(pyrobed_decomposition PUBLIC pyrobed::particles PRIVATE pyrobed_warnings)
