#pragma once
// The reaction step of the engine (docs/chemistry.md, "In the engine"): every owned particle of
// the reactive material advances its solid masses with the exact step integrate() at its own
// temperature T_p (held over the step), and then
//   mass  m = cellulose + active + char          (1/m and 1/I = 1/(0.4 m r²) follow)
//   T_p  += Q / (m c_p)                           Q = -Σ ΔH_j m_j over the step (J); m the mass
//                                                 at the end of the step, c_p the material's
//   d     = Di Blasi's d(d0, masses, M_w0)        (with shrinkage; else the radius is kept)
// The particle's heat capacity is m(t) c_p of its material: the solid species share the
// material's c_p (the paper's cellulose 2300 J/kg/K), so a particle's capacity falls with its
// mass. The tar and gas released go to tar_released / gas_released (kg over the step) for the
// deposit to the gas; the rates and the heat rate are the step's means.
#include "chemistry/kinetics.hpp"
#include "chemistry/particle_fields.hpp"
#include "chemistry/shrinkage.hpp"
#include "particles/particle_store.hpp"

#include <optional>
#include <vector>

namespace pyrobed::chemistry {

struct ReactionParams {
    int material = -1;                         ///< index of the reactive material
    KineticParams kinetics{};                  ///< k1..k3, Y
    double heat_capacity = 0.0;                ///< c_p of the reactive material, J/(kg K)
    std::optional<ShrinkagePattern> shrinkage; ///< none: constant radius
};

/// This rank's totals of one reaction step (owned particles), kg and J.
struct ReactionTotals {
    double tar = 0.0, gas = 0.0, char_gain = 0.0;
    double solid_loss = 0.0;   ///< Σ (mass before - mass after) = tar + gas to round-off
    double heat_j = 0.0;       ///< Σ Q
    std::size_t particles = 0; ///< reactive particles stepped
};

/// One reaction step of dt (s) for the owned particles of params.material. temperature: T_p of
/// the store (thermal::ParticleFields), K. Throws NumericalError (integrate()) on a bad state,
/// naming the particle.
ReactionTotals react(particles::ParticleStore& p, const ParticleFields& f,
                     std::vector<double>& temperature, const ReactionParams& params, double dt);

} // namespace pyrobed::chemistry
