#pragma once
// Velocity Verlet for translation and rotation (PHYSICS.md §3): half kick + drift, forces, half
// kick. Gravity enters as an acceleration in the kicks. The loops are memory bound, so the first
// kick, the drift, the skin check and the clearing of the force accumulators share one pass
// (with the previous step's closing half kick when nobody looked at the velocities in between),
// and monodisperse single-material scenes (Uniform) use constant 1/m and 1/I.
#include "base/vec3.hpp"
#include "particles/particle_store.hpp"

namespace pyrobed::particles {

/// v += dt/2 (F/m + g), ω += dt/2 T/I, then F = T = 0 (consumed), x += dt v, for owned
/// particles. Closing: first apply the previous step's closing half kick with the same forces
/// (the same two roundings as half_kick() then kick_drift(), in one pass over the fields).
/// Returns true when some particle has moved more than max_disp since the last neighbour-list
/// build.
template <bool Uniform, bool Closing = false>
bool kick_drift(ParticleStore& p, double dt, const Vec3& g, double max_disp) {
    const double h = 0.5 * dt;
    const std::size_t n = p.n_owned();
    const double lim2 = max_disp * max_disp;
    const double im0 = n > 0 ? p.inv_mass[0] : 0.0, ii0 = n > 0 ? p.inv_inertia[0] : 0.0;
    Vec3 *v = p.v.data(), *w = p.omega.data(), *f = p.force.data(), *t = p.torque.data();
    Vec3* x = p.x.data();
    const Vec3* xb = p.x_at_build.data();
    bool exceeded = false;
    for (std::size_t i = 0; i < n; ++i) {
        const double im = Uniform ? im0 : p.inv_mass[i];
        const double ii = Uniform ? ii0 : p.inv_inertia[i];
        if constexpr (Closing) {
            v[i] += h * (im * f[i] + g);
            w[i] += (h * ii) * t[i];
        }
        v[i] += h * (im * f[i] + g);
        w[i] += (h * ii) * t[i];
        x[i] += dt * v[i]; // before the stores to f and t, which might alias v for the compiler
        f[i] = Vec3{};
        t[i] = Vec3{};
        const Vec3 d = x[i] - xb[i];
        exceeded |= dot(d, d) > lim2;
    }
    return exceeded;
}

/// v += dt/2 (F/m + g), ω += dt/2 T/I for owned particles.
template <bool Uniform> void half_kick(ParticleStore& p, double dt, const Vec3& g) {
    const double h = 0.5 * dt;
    const std::size_t n = p.n_owned();
    const double im0 = n > 0 ? p.inv_mass[0] : 0.0, ii0 = n > 0 ? p.inv_inertia[0] : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double im = Uniform ? im0 : p.inv_mass[i];
        const double ii = Uniform ? ii0 : p.inv_inertia[i];
        p.v[i] += h * (im * p.force[i] + g);
        p.omega[i] += (h * ii) * p.torque[i];
    }
}

/// True when all local particles (owned and ghosts) share material, radius and mass: the
/// Uniform fast paths of the kicks and the pair loop apply.
inline bool uniform_particles(const ParticleStore& p) {
    for (std::size_t i = 1; i < p.n_local(); ++i)
        if (p.mass[i] != p.mass[0] || p.radius[i] != p.radius[0] || p.material[i] != p.material[0])
            return false;
    return true;
}

} // namespace pyrobed::particles
