#pragma once
// The particle energy balance m c_p dT/dt = q_fp + q_pc + q_pfp (PHYSICS.md §3, eq. 13 without
// the reaction heat, which comes with pyrolysis), explicit Euler: each mechanism is applied at
// its own cadence (conduction every heat.every_steps DEM steps, convection every fluid step),
// from the rates of the current configuration.
#include "particles/particle_store.hpp"

#include <cstdint>
#include <initializer_list>
#include <vector>

namespace pyrobed::thermal {

struct TemperatureStep {
    /// max over owned particles of dt ΣG/(m c_p), the explicit step's stability number (ΣG: the
    /// particle's conductances of the mechanisms applied, W/K; oscillating above 1, unstable
    /// above 2)
    double heat_number = 0.0;
    std::uint64_t heat_number_id = 0; // the particle that has it
};

/// T_p += dt Σ_rates rate_i / (m c_p) for the owned particles; inv_heat_capacity per material
/// (1/c_p, kg K/J), conductance_sum per owned particle (W/K) of the same mechanisms.
TemperatureStep advance_temperature(particles::ParticleStore& p, std::vector<double>& temperature,
                                    std::initializer_list<const std::vector<double>*> rates,
                                    const std::vector<double>& inv_heat_capacity,
                                    const std::vector<double>& conductance_sum, double dt);

} // namespace pyrobed::thermal
