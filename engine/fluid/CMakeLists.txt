# hypre as Debian 12 ships it (libhypre-dev 2.26: /usr/include/hypre, libHYPRE, no pkg-config
# file, no CMake package): find it by hand.
find_path(HYPRE_INCLUDE_DIR HYPRE_struct_ls.h PATH_SUFFIXES hypre REQUIRED)
find_library(HYPRE_LIBRARY NAMES HYPRE REQUIRED)

add_library(pyrobed_fluid
  pressure_solver.cpp
  gas_params.cpp
  gas_state.cpp
  gas_mixture.cpp
  gas_energy.cpp
  species.cpp
  gas_solver.cpp
  gas_guard.cpp)
add_library(pyrobed::fluid ALIAS pyrobed_fluid)
target_include_directories(pyrobed_fluid PRIVATE ${HYPRE_INCLUDE_DIR})
target_link_libraries(pyrobed_fluid PUBLIC pyrobed::grid pyrobed::chemistry PRIVATE ${HYPRE_LIBRARY} pyrobed_warnings)
