add_library(pyrobed_coupling
  dpvm.cpp
  cell_window.cpp
  drag_models.cpp
  reference_velocities.cpp)
add_library(pyrobed::coupling ALIAS pyrobed_coupling)
# Depends on base (errors, Vec3) and on the header-only grid geometry contract
# (grid/grid_geometry.hpp, reached through base's include directory); link pyrobed::grid here
# once grid/ is a target. No MPI: deposits to ghost cells are reverse-summed by grid/.
target_link_libraries(pyrobed_coupling PUBLIC pyrobed::base PRIVATE pyrobed_warnings)
