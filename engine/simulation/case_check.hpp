#pragma once
// `pyrobed check`: what a case would do, without running it.
#include "simulation/case.hpp"

#include <ostream>

namespace pyrobed::simulation {

/// A feeder's port against its particle rate (docs/feeding.md): ṅ = ṁ / m_p particles per
/// second each need d / v to clear their own diameter at the entry velocity v, so ṅ d / v
/// particles are in transit in the port at a time (the occupancy); a port of area A holds
/// A / d² of them side by side (the capacity). check warns when occupancy / capacity >
/// port_occupancy_limit.
struct PortOccupancy {
    double particle_mass_kg = 0, particles_per_s = 0, area_m2 = 0;
    double occupancy = 0, capacity = 0;
};
inline constexpr double port_occupancy_limit = 0.5;
PortOccupancy port_occupancy(const particles::FeederParams& f);

/// Print particle counts, memory estimate, collision times and t_c/dt, the gas, heat,
/// chemistry, feeders and removal, and the decomposition for `ranks` simulation ranks. Returns 0
/// when the case can run, 2 when t_c/dt is below the error threshold (and not overridden). Serial;
/// no MPI communication.
int check_case(const Case& c, int ranks, std::ostream& out);

} // namespace pyrobed::simulation
