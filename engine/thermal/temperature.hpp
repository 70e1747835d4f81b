#pragma once
// The particle energy balance m c_p dT/dt = q_fp + q_pc + q_pfp (PHYSICS.md §3, eq. 13 without
// the reaction heat, which comes with pyrolysis), explicit Euler over one heat step of length
// dt_heat = heat.every_steps × Δt, from the rates of the current configuration.
#include "particles/particle_store.hpp"
#include "thermal/particle_fields.hpp"

#include <cstdint>
#include <vector>

namespace pyrobed::thermal {

struct TemperatureStep {
    /// max over owned particles of dt_heat ΣG/(m c_p), the explicit step's stability number
    /// (ΣG: the particle's conductances to neighbours, walls and gas, W/K; unstable above 2,
    /// oscillating above 1)
    double heat_number = 0.0;
    std::uint64_t heat_number_id = 0; // the particle that has it
};

/// T_p += dt_heat (q_convection + q_contact + q_pfp) / (m c_p) for the owned particles;
/// inv_heat_capacity per material (1/c_p, kg K/J), conductance_sum per owned particle (W/K).
TemperatureStep advance_temperature(particles::ParticleStore& p, const ParticleFields& f,
                                    const std::vector<double>& inv_heat_capacity,
                                    const std::vector<double>& conductance_sum, double dt_heat);

} // namespace pyrobed::thermal
