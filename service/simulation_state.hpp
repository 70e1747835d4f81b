#pragma once
// The DEM state in checkpoints (docs/checkpoint-format.md): particles (every checkpointed field
// of the field table), contact history, decomposition cuts and counters.
#include "service/state_registry.hpp"
#include "simulation/simulation.hpp"

namespace pyrobed::service {

/// Section "particles" + "contact" + "decomposition" (group names fixed by the format).
StateSection simulation_section(simulation::Simulation& sim, MPI_Comm sim_comm);

} // namespace pyrobed::service
