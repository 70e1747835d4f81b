#pragma once
// The per-particle fields of pyrolysis, declared in the particle store's registry by this module
// (particles/particle_store.hpp), like thermal::ParticleFields:
//   cellulose, active, char_mass   the solid masses, kg (sum = the particle's mass)
//   initial_diameter, initial_wood_mass   d0 (m) and M_w0 = cellulose + active at insertion (kg),
//                                  for the shrinkage law (chemistry/shrinkage.hpp)
//   rate_primary, rate_tar, rate_char_gas   the reactant mass converted by k1, k2, k3 over the
//                                  last reaction step divided by it, kg/s
//   reaction_heat                  Q/Δt of the last reaction step, W (> 0 heats the particle)
//   tar_released, gas_released     the masses released to the gas by the last reaction step,
//                                  kg (scratch of the step: read by the deposit of the same
//                                  fluid step; not checkpointed, never to ghosts)
// Masses and the initial values migrate, are checkpointed with no restart default (a checkpoint
// written before them is refused by name), exported and recorded; the rates and the heat restart
// at 0 (outputs of the next step). Only particles of the reactive material carry non-zero values.
#include "particles/particle_store.hpp"

#include <type_traits>
#include <vector>

namespace pyrobed::chemistry {

struct ParticleFields {
    particles::FieldId<double> cellulose, active, char_mass;          // kg
    particles::FieldId<double> initial_diameter, initial_wood_mass;   // m, kg
    particles::FieldId<double> rate_primary, rate_tar, rate_char_gas; // kg/s
    particles::FieldId<double> reaction_heat;                         // W
    particles::FieldId<double> tar_released, gas_released;            // kg, last step

    static ParticleFields declare(particles::ParticleStore& p);
    static ParticleFields of(const particles::ParticleStore& p);

    template <class Store> struct View {
        using Vec = std::conditional_t<std::is_const_v<Store>, const std::vector<double>&,
                                       std::vector<double>&>;
        Vec cellulose, active, char_mass, initial_diameter, initial_wood_mass, rate_primary,
            rate_tar, rate_char_gas, reaction_heat, tar_released, gas_released;
    };
    template <class Store> View<Store> view(Store& p) const {
        return {p[cellulose],         p[active],       p[char_mass],   p[initial_diameter],
                p[initial_wood_mass], p[rate_primary], p[rate_tar],    p[rate_char_gas],
                p[reaction_heat],     p[tar_released], p[gas_released]};
    }
};

/// The chemistry fields of owned particle i, newly added with mass p.mass[i] and radius
/// p.radius[i]: all cellulose (reactive material) or all zero (any other material), d0 and M_w0
/// of the new particle, rates and releases 0. Call it for every particle a scene adds
/// (insertion at set-up, feeders).
void init_new_particle(particles::ParticleStore& p, const ParticleFields& f, std::size_t i,
                       bool reactive);

} // namespace pyrobed::chemistry
