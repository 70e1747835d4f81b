add_library(pyrobed_coupling
  dpvm.cpp
  cell_window.cpp
  drag_models.cpp
  particle_fields.cpp
  particle_gas.cpp
  reference_velocities.cpp)
add_library(pyrobed::coupling ALIAS pyrobed_coupling)
# The kernels (dpvm, deposition, interpolation, drag) depend on base and the grid geometry
# only; particle_gas (the coupling of one fluid step) works on grid fields and particles.
target_link_libraries(pyrobed_coupling PUBLIC pyrobed::base pyrobed::grid pyrobed::particles
  pyrobed::thermal
  PRIVATE pyrobed_warnings)
