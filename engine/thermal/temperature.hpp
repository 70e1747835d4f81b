#pragma once
// The particle energy balance C dT/dt = q_fp + q_pc + q_pfp (PHYSICS.md §3, eq. 13 without
// the reaction heat, which the reaction step applies), explicit Euler: each mechanism is applied
// at its own cadence (conduction every heat.every_steps DEM steps, convection every fluid step),
// from the rates of the current configuration. C = m c_p of the material, or, for the particles
// of a reacting material, C from their composition (composition_heat_capacity, heat_laws.hpp).
#include "particles/particle_store.hpp"

#include <cstdint>
#include <initializer_list>
#include <vector>

namespace pyrobed::thermal {

struct TemperatureStep {
    /// max over owned particles of dt ΣG/C, the explicit step's stability number (ΣG: the
    /// particle's conductances of the mechanisms applied, W/K; oscillating above 1, unstable
    /// above 2)
    double heat_number = 0.0;
    std::uint64_t heat_number_id = 0; // the particle that has it
};

/// The particles of one material whose heat capacity comes from their composition (pyrolysis):
/// C = (cellulose + active) c_p,wood + char c_p,char (composition_heat_capacity), J/K, from the
/// store's chemistry fields (kg, owned entries).
struct CompositionCapacity {
    int material = -1;
    const std::vector<double>* cellulose = nullptr;
    const std::vector<double>* active = nullptr;
    const std::vector<double>* char_mass = nullptr;
    double wood_heat_capacity = 0.0, char_heat_capacity = 0.0; // J/(kg K)
};

/// T_p += dt Σ_rates rate_i / C_i for the owned particles; C_i = m_i c_p with inv_heat_capacity
/// per material (1/c_p, kg K/J), except the particles of composition->material (when given),
/// whose C_i is their composition's. conductance_sum per owned particle (W/K) of the same
/// mechanisms. Without composition (or for the other materials) the arithmetic is
/// dt (1/m) (1/c_p) q, the same bits as before composition capacities existed.
TemperatureStep advance_temperature(particles::ParticleStore& p, std::vector<double>& temperature,
                                    std::initializer_list<const std::vector<double>*> rates,
                                    const std::vector<double>& inv_heat_capacity,
                                    const std::vector<double>& conductance_sum, double dt,
                                    const CompositionCapacity* composition = nullptr);

} // namespace pyrobed::thermal
