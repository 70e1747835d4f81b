add_library(pyrobed_particles
  particle_store.cpp
  neighbor_list.cpp
  insertion.cpp
  close_pairs.cpp
  feeder.cpp)
add_library(pyrobed::particles ALIAS pyrobed_particles)
target_link_libraries(pyrobed_particles PUBLIC pyrobed::base PRIVATE pyrobed_warnings)
