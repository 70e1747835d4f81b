#pragma once
// Gas-particle convection (PHYSICS.md §3.4, eq. 24-26) of the owned particles from the gas
// frozen at the particle (ParticleFields, sampled at the last fluid step):
//   q_i = h A (T_f − T_p),  A = π d², h = Nu k_f / d,  Nu = Gunn(ε_f, Re, Pr),
//   Re = ε_f ρ_f d |u_f − v| / μ_f (with ε_f, as Hu et al. and MFiX's two-fluid model; MFiX-DEM
//   leaves ε_f out, docs/heat-transfer.md), Pr = c_p,f μ_f / k_f.
// The gas receives −q: each particle's heat for the gas accumulates (J) until the next deposit,
// which spreads it with the particle's DPVM weights (conservative across ranks, like the drag).
#include "coupling/particle_fields.hpp"
#include "particles/particle_store.hpp"
#include "thermal/particle_fields.hpp"

#include <vector>

namespace pyrobed::coupling {

struct GasHeatProperties {
    double viscosity = 0.0;     // μ_f, Pa s
    double heat_capacity = 0.0; // c_p,f, J/(kg K)
    double conductivity = 0.0;  // k_f, W/(m K)
};

/// heat_convection of the owned particles; gas_temperature: T_f at each owned particle, or
/// nullptr for a gas of uniform temperature `uniform_temperature` (a bath: heat_to_gas is then
/// nullptr too). heat_to_gas[i] −= q_i dt_heat (J); conductance_sum[i] += h A (W/K).
void convect(particles::ParticleStore& p, const ParticleFields& gas_fields,
             const thermal::ParticleFields& heat_fields, const GasHeatProperties& gas,
             const std::vector<double>* gas_temperature, double uniform_temperature, double dt_heat,
             std::vector<double>* heat_to_gas, std::vector<double>& conductance_sum);

} // namespace pyrobed::coupling
