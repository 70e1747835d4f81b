# The run service (ARCHITECTURE.md §5-§7): the run loop around the Simulation with its triggers,
# checkpoints of every module's state (one registry), the link to the analysis ranks, VTK and
# live status. The engine modules below it know nothing of files or analysis ranks.
add_library(pyrobed_service
  budget_csv.cpp
  checkpoints.cpp
  gas_state_section.cpp
  gas_vtk.cpp
  record_fields.cpp
  run_service.cpp
  vtk_output.cpp
  simulation_state.cpp)
add_library(pyrobed::service ALIAS pyrobed_service)
target_include_directories(pyrobed_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pyrobed_service PUBLIC pyrobed::simulation pyrobed::checkpoint
  PRIVATE pyrobed::insitu pyrobed::vtkio pyrobed::monitor pyrobed_warnings)
target_compile_definitions(pyrobed_service PRIVATE PYROBED_VERSION="${PROJECT_VERSION}")

# The sbatch script of `pyrobed submit` (job chains, sweeps): text only, no MPI or Slurm calls.
add_library(pyrobed_slurm slurm_script.cpp)
add_library(pyrobed::slurm ALIAS pyrobed_slurm)
target_include_directories(pyrobed_slurm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pyrobed_slurm PUBLIC pyrobed::base PRIVATE pyrobed_warnings)
