#pragma once
// The per-particle fields of the gas-particle coupling, declared in the particle store's field
// registry by this module (particles/particle_store.hpp): the gas frozen at the particle over a
// fluid step and the sub-step sums of the exchange for the gas. They migrate with their particle
// (neighbour rebuilds never touch the coupling), are checkpointed (a run continues bit for bit)
// and never go to ghosts. One more, `drag_force`, is for looking (recorded and exported, not
// checkpointed): the drag the last DEM step applied to the particle.
#include "particles/particle_store.hpp"

namespace pyrobed::coupling {

struct ParticleFields {
    particles::FieldId<Vec3> gas_velocity;           // u_f at the particle, m/s
    particles::FieldId<Vec3> gas_pressure_gradient;  // ∇p at the particle, Pa/m
    particles::FieldId<double> gas_volume_fraction;  // ε_f at the particle
    particles::FieldId<double> gas_density;          // ρ_f at the particle, kg/m³
    particles::FieldId<Vec3> gas_drag_law;           // the drag law's frozen (a, b, c)
    particles::FieldId<double> drag_coefficient_sum; // Σ over sub-steps of K = V β/ε_s, kg/s
    particles::FieldId<Vec3> drag_momentum_sum;      // Σ K v, N
    /// f_d = K (u_f − v) of the latest add_forces() (the drag part only, without the
    /// pressure-gradient force −V ∇p), N. Written by every DEM step's add_forces(), so it is
    /// not checkpointed: a resumed run rewrites it before any record or VTK file reads it.
    particles::FieldId<Vec3> drag;

    /// Declares the fields in p (once per store).
    static ParticleFields declare(particles::ParticleStore& p);
    /// The handles of fields declared earlier (InternalError if p has none).
    static ParticleFields of(const particles::ParticleStore& p);

    /// The vectors of p, named as the fields (one look-up per call, not per particle).
    template <class Store> struct View {
        template <class T>
        using Vec =
            std::conditional_t<std::is_const_v<Store>, const std::vector<T>&, std::vector<T>&>;
        Vec<Vec3> gas_velocity, gas_pressure_gradient;
        Vec<double> gas_volume_fraction, gas_density;
        Vec<Vec3> gas_drag_law;
        Vec<double> drag_coefficient_sum;
        Vec<Vec3> drag_momentum_sum;
        Vec<Vec3> drag;
    };
    template <class Store> View<Store> view(Store& p) const {
        return {p[gas_velocity], p[gas_pressure_gradient], p[gas_volume_fraction], p[gas_density],
                p[gas_drag_law], p[drag_coefficient_sum],  p[drag_momentum_sum],   p[drag]};
    }
};

} // namespace pyrobed::coupling
