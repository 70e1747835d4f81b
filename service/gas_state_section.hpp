#pragma once
// The gas state in checkpoints (docs/checkpoint-format.md, group "gas"): every field's owned
// cells (or faces) with their global linear indices, so that any number of ranks can read it
// back (each takes the entries it owns). With the particle fields (the frozen gas at each
// particle and its drag sums) this is the whole coupled state at any DEM step.
#include "service/state_registry.hpp"
#include "simulation/simulation.hpp"

namespace pyrobed::service {

StateSection gas_section(simulation::Simulation& sim);

} // namespace pyrobed::service
