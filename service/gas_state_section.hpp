#pragma once
// The gas state in checkpoints (docs/checkpoint-format.md, group "gas"): every field's owned
// cells (or faces) with their global linear indices, so that any number of ranks can read it
// back (each takes the entries it owns). Checkpoints of gas runs are written on fluid-step
// boundaries only, where nothing else of the coupling is pending.
#include "service/state_registry.hpp"
#include "simulation/simulation.hpp"

namespace pyrobed::service {

StateSection gas_section(simulation::Simulation& sim);

} // namespace pyrobed::service
