#pragma once
// Velocity Verlet for translation and rotation (PHYSICS.md §3): half kick, drift, forces, half
// kick. Gravity enters as an acceleration in the kicks.
#include "base/vec3.hpp"
#include "particles/particle_store.hpp"

namespace pyrobed::particles {

/// v += dt/2 (F/m + g), ω += dt/2 T/I for owned particles.
inline void half_kick(ParticleStore& p, double dt, const Vec3& g) {
    const double h = 0.5 * dt;
    const std::size_t n = p.n_owned();
    for (std::size_t i = 0; i < n; ++i) {
        p.v[i] += h * (p.inv_mass[i] * p.force[i] + g);
        p.omega[i] += (h * p.inv_inertia[i]) * p.torque[i];
    }
}

/// x += dt v for owned particles. Returns true when some particle has moved more than
/// max_disp from its position at the last neighbour-list build.
inline bool drift(ParticleStore& p, double dt, double max_disp) {
    const std::size_t n = p.n_owned();
    const double lim2 = max_disp * max_disp;
    bool exceeded = false;
    for (std::size_t i = 0; i < n; ++i) {
        p.x[i] += dt * p.v[i];
        const Vec3 d = p.x[i] - p.x_at_build[i];
        exceeded |= dot(d, d) > lim2;
    }
    return exceeded;
}

} // namespace pyrobed::particles
