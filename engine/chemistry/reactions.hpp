#pragma once
// The reaction step of the engine (docs/chemistry.md, "In the engine"): every owned particle of
// the reactive material advances its solid masses with the exact step integrate() at its own
// temperature T_p (held over the step), and then
//   mass  m = cellulose + active + char          (1/m and 1/I = 1/(0.4 m r²) follow)
//   T_p  += Q / C'                                Q = -Σ ΔH_j m_j over the step (J); C' the
//                                                 heat capacity at the end of the step
//   d     = Di Blasi's d(d0, masses, M_w0)        (with shrinkage; else the radius is kept)
// The particle's heat capacity comes from its composition (PHYSICS.md §3.4-3.5):
//   C = (M_cellulose + M_active) c_p,wood + M_char c_p,char  (thermal::composition_heat_capacity)
// active cellulose keeps the material's c_p (the paper's cellulose 2300 J/kg/K), char has its
// own (chemistry.char_heat_capacity_j_kg_k, the paper's 1100). The tar and gas released go to
// tar_released / gas_released (kg over the step) for the deposit to the gas; the rates and the
// heat rate are the step's means.
#include "chemistry/kinetics.hpp"
#include "chemistry/particle_fields.hpp"
#include "chemistry/shrinkage.hpp"
#include "particles/particle_store.hpp"

#include <optional>
#include <vector>

namespace pyrobed::chemistry {

struct ReactionParams {
    int material = -1;               ///< index of the reactive material
    KineticParams kinetics{};        ///< k1..k3, Y
    double heat_capacity = 0.0;      ///< c_p of the reactive material (cellulose, active), J/(kg K)
    double char_heat_capacity = 0.0; ///< c_p of its char, J/(kg K)
    double reference_temperature = 0.0;        ///< T_ref of the budget's enthalpies, K
    std::optional<ShrinkagePattern> shrinkage; ///< none: constant radius
};

/// This rank's totals of one reaction step (owned particles), kg and J.
struct ReactionTotals {
    double tar = 0.0, gas = 0.0, char_gain = 0.0;
    double solid_loss = 0.0; ///< Σ (mass before - mass after) = tar + gas to round-off
    double heat_j = 0.0;     ///< Σ Q
    /// Σ (C - C') (T_p - T_ref), J: the sensible enthalpy the step's change of composition takes
    /// out of the particles at T_p before the step, each solid species with its own c_p (the
    /// released tar and gas leave with the active cellulose's c_p; the char formed from it
    /// changes its c_p to the char's). With T_p += Q / C' it closes the particles' energy
    /// balance: C' θ' = C θ + Q - (C - C') θ, θ = T_p - T_ref.
    double mass_loss_enthalpy = 0.0;
    std::size_t particles = 0; ///< reactive particles stepped
};

/// One reaction step of dt (s) for the owned particles of params.material. temperature: T_p of
/// the store (thermal::ParticleFields), K. Throws NumericalError (integrate()) on a bad state,
/// naming the particle.
ReactionTotals react(particles::ParticleStore& p, const ParticleFields& f,
                     std::vector<double>& temperature, const ReactionParams& params, double dt);

} // namespace pyrobed::chemistry
