#pragma once
// The per-particle fields of heat transfer, declared in the particle store's registry by this
// module (particles/particle_store.hpp): the temperature and the heat rates of the last heat
// step by mechanism. T_p goes to ghosts every step (conduction reads the neighbours'); the
// rates are owned-only. All are checkpointed; the rates restart at 0 from a checkpoint that
// predates them (they are outputs, recomputed at the next heat step), T_p has no default.
#include "particles/particle_store.hpp"

#include <type_traits>

namespace pyrobed::thermal {

struct ParticleFields {
    particles::FieldId<double> temperature;     // T_p, K
    particles::FieldId<double> heat_convection; // q_fp, W (from the gas; > 0 heats the particle)
    particles::FieldId<double> heat_contact;    // Σ contact conduction from particles and walls, W
    particles::FieldId<double> heat_pfp;        // Σ particle-fluid-particle conduction, W

    static ParticleFields declare(particles::ParticleStore& p);
    static ParticleFields of(const particles::ParticleStore& p);

    template <class Store> struct View {
        using Vec = std::conditional_t<std::is_const_v<Store>, const std::vector<double>&,
                                       std::vector<double>&>;
        Vec temperature, heat_convection, heat_contact, heat_pfp;
    };
    template <class Store> View<Store> view(Store& p) const {
        return {p[temperature], p[heat_convection], p[heat_contact], p[heat_pfp]};
    }
};

} // namespace pyrobed::thermal
