#pragma once
// `pyrobed check`: what a case would do, without running it.
#include "simulation/case.hpp"

#include <ostream>

namespace pyrobed::simulation {

/// Print particle counts, memory estimate, collision times and t_c/dt, and the decomposition
/// for `ranks` simulation ranks. Returns 0 when the case can run, 2 when t_c/dt is below the
/// error threshold (and not overridden). Serial; no MPI communication.
int check_case(const Case& c, int ranks, std::ostream& out);

} // namespace pyrobed::simulation
