#pragma once
// Gas-particle drag (PHYSICS.md §3.2; Hu et al. 2019 eq. 20-23; Gidaspow 1994, Wen & Yu 1966,
// Ergun 1952). A law gives the interphase momentum exchange coefficient β (kg/m^3/s): the gas
// in a cell feels -β (u_f - v) per unit volume, and particle i
//     f_d,i = V_p,i β/ε_s (u_f - v_i) = K_i (u_f - v_i),   K_i = V_p,i β/ε_s  (kg/s).
// Every law is written for β/ε_s, which has no 1/ε_s, so ε_s -> 0 is safe: K stays finite and
// for Wen-Yu at ε_f = 1 (an isolated particle) it is exactly the single-sphere drag,
// f_d = ½ ρ_f C_D (π d_p²/4) |u_f - v| (u_f - v), Stokes 3π μ d_p (u_f - v) as Re -> 0, while
// β = ε_s (β/ε_s) -> 0 for the gas. No law ever divides by ε_s or by Re.
//
//   Re = ε_f ρ_f d_p |u_f - v| / μ_f
//   Wen-Yu:   β/ε_s = ¾ C_D ε_f ρ_f |u_f - v| ε_f^-2.65 / d_p
//                   = ¾ (C_D Re) μ_f ε_f^-2.65 / d_p²            (finite at Re = 0)
//             C_D = 24/Re (1 + 0.15 Re^0.687) for Re < 1000, else 0.44 (Schiller-Naumann)
//   Ergun:    β/ε_s = 150 ε_s μ_f / (ε_f d_p²) + 1.75 ρ_f |u_f - v| / d_p
//   Gidaspow: Ergun for ε_f <= 0.8, Wen-Yu for ε_f > 0.8 (switch, no blending, as in the paper)
//
// Dispatch once per loop (STYLE.md): DragLaw is a std::variant of the law types, chosen by name
// from the registry table in drag_models.cpp; particle_drag_coefficients() visits it once
// around its loop. A new law is one struct here, one variant alternative and one table row.
#include "base/vec3.hpp"

#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <variant>

namespace pyrobed::coupling {

/// What a drag law needs at one particle (SI units).
struct DragInput {
    double eps_f = 1.0; // gas volume fraction at the particle, (0, 1]
    double rho_f = 0.0; // gas density, kg/m^3
    double mu_f = 0.0;  // gas dynamic viscosity, Pa s
    double d_p = 0.0;   // the particle's own diameter, m
    double slip = 0.0;  // |u_f - v|, m/s
};

/// Particle Reynolds number Re = ε_f ρ_f d_p |u_f - v| / μ_f (PHYSICS.md §3.2).
inline double particle_reynolds(const DragInput& in) {
    return in.eps_f * in.rho_f * in.d_p * in.slip / in.mu_f;
}

/// Schiller-Naumann C_D Re: 24 (1 + 0.15 Re^0.687) for Re < 1000, 0.44 Re above (finite at 0).
inline double schiller_naumann_cd_re(double re) {
    return re < 1000.0 ? 24.0 * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44 * re;
}
/// Schiller-Naumann drag coefficient C_D (Re > 0).
inline double schiller_naumann_cd(double re) {
    return re < 1000.0 ? 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44;
}

/// Wen-Yu β/ε_s (kg/m^3/s).
inline double wen_yu_beta_over_eps_s(const DragInput& in) {
    const double cd_re = schiller_naumann_cd_re(particle_reynolds(in));
    return 0.75 * cd_re * in.mu_f * std::pow(in.eps_f, -2.65) / (in.d_p * in.d_p);
}
/// Ergun β/ε_s (kg/m^3/s).
inline double ergun_beta_over_eps_s(const DragInput& in) {
    const double eps_s = 1.0 - in.eps_f;
    return 150.0 * eps_s * in.mu_f / (in.eps_f * in.d_p * in.d_p) +
           1.75 * in.rho_f * in.slip / in.d_p;
}
/// Gidaspow's switch: Ergun at ε_f <= gidaspow_switch, Wen-Yu above.
inline constexpr double gidaspow_switch = 0.8;
inline double gidaspow_beta_over_eps_s(const DragInput& in) {
    return in.eps_f <= gidaspow_switch ? ergun_beta_over_eps_s(in) : wen_yu_beta_over_eps_s(in);
}

// ---- the laws behind the interface: name + β/ε_s ----

struct WenYuDrag {
    static constexpr std::string_view name = "wen_yu";
    double beta_over_eps_s(const DragInput& in) const { return wen_yu_beta_over_eps_s(in); }
};
struct ErgunDrag {
    static constexpr std::string_view name = "ergun";
    double beta_over_eps_s(const DragInput& in) const { return ergun_beta_over_eps_s(in); }
};
struct GidaspowDrag {
    static constexpr std::string_view name = "gidaspow";
    double beta_over_eps_s(const DragInput& in) const { return gidaspow_beta_over_eps_s(in); }
};

using DragLaw = std::variant<WenYuDrag, ErgunDrag, GidaspowDrag>;

struct DragLawEntry {
    std::string_view name; // the name a case file uses
    DragLaw law;
    std::string_view description;
};

/// The registry: every law a case file can name.
std::span<const DragLawEntry> drag_laws();
/// The law called `name`; InputError listing the valid names otherwise.
DragLaw drag_law_from_name(std::string_view name);
std::string_view drag_law_name(const DragLaw& law);

/// Throws NumericalError unless 0 < ε_f <= 1, ρ_f > 0, μ_f > 0, d_p > 0, slip >= 0, all finite
/// (ε_f <= 0 means the particles overfill a cell). `what` names the particle in the message.
void check_drag_input(const DragInput& in, std::string_view what = "drag");

/// β and the particle coefficient K = V_p β/ε_s of one particle (checked; visits per call, for
/// tests and diagnostics, not for particle loops).
struct DragCoefficients {
    double beta = 0.0;                 // kg/m^3/s
    double particle_coefficient = 0.0; // K, kg/s: f_d = K (u_f - v)
};
DragCoefficients evaluate_drag(const DragLaw& law, const DragInput& in, double particle_volume);

/// K_i = V_i β/ε_s for i in [0, out.size()); each input checked (NumericalError naming i).
void particle_drag_coefficients(const DragLaw& law, std::span<const DragInput> in,
                                std::span<const double> particle_volume, std::span<double> out);

/// Drag force f_d = K (u_f - v), N.
constexpr Vec3 drag_force(double k, const Vec3& u_f, const Vec3& v) {
    return k * (u_f - v);
}
/// Pressure-gradient force f_p = -V_p ∇p, N (∇p interpolated to the particle, Pa/m; in model A
/// the gas feels -ε_f ∇p, which carries the reaction, so f_p is not deposited).
constexpr Vec3 pressure_gradient_force(double particle_volume, const Vec3& grad_p) {
    return -particle_volume * grad_p;
}

} // namespace pyrobed::coupling
