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

// ---- the frozen gas: K as a function of the slip alone ----
// Over a fluid step the gas at a particle is frozen (ε_f, ρ_f fixed), so K = V_p β/ε_s depends
// on the slip s = |u_f - v| only. The laws above, multiplied out:
//   Ergun:   K(s) = a + b s,   a = 150 V ε_s μ_f / (ε_f d_p²),  b = 1.75 V ρ_f / d_p
//   Wen-Yu:  K(s) = a (1 + 0.15 (c s)^0.687) for c s < 1000, a (0.44/24) c s above,
//            a = 18 V μ_f ε_f^-2.65 / d_p²  (= ¾ · 24 · V μ_f ε_f^-2.65 / d_p²),
//            c = ε_f ρ_f d_p / μ_f  (Re per unit slip)
// FrozenDrag holds (a, b, c) of one particle, c > 0 marking the Wen-Yu form (Gidaspow picks
// one by ε_f). The particle loop of every DEM sub-step then needs one square root and no
// division; the result equals V β/ε_s of the law to round-off (tested to 1e-14).
struct FrozenDrag {
    double a = 0.0; // kg/s
    double b = 0.0; // kg/m (Ergun form)
    double c = 0.0; // s/m (Wen-Yu form; 0 for Ergun)
};

inline FrozenDrag ergun_frozen(const DragInput& in, double vol) {
    const double eps_s = 1.0 - in.eps_f;
    return {150.0 * vol * eps_s * in.mu_f / (in.eps_f * in.d_p * in.d_p),
            1.75 * vol * in.rho_f / in.d_p, 0.0};
}
inline FrozenDrag wen_yu_frozen(const DragInput& in, double vol) {
    return {18.0 * vol * in.mu_f * std::pow(in.eps_f, -2.65) / (in.d_p * in.d_p), 0.0,
            in.eps_f * in.rho_f * in.d_p / in.mu_f};
}
/// K (kg/s) at slip s (m/s) from the frozen coefficients.
inline double frozen_k(const FrozenDrag& f, double s) {
    if (f.c == 0.0) return f.a + f.b * s;
    const double re = f.c * s;
    return re < 1000.0 ? f.a * (1.0 + 0.15 * std::pow(re, 0.687)) : f.a * (0.44 / 24.0) * re;
}

// ---- the laws behind the interface: name, β/ε_s, and the frozen form of K = V β/ε_s ----

struct WenYuDrag {
    static constexpr std::string_view name = "wen_yu";
    double beta_over_eps_s(const DragInput& in) const { return wen_yu_beta_over_eps_s(in); }
    FrozenDrag freeze(const DragInput& in, double vol) const { return wen_yu_frozen(in, vol); }
};
struct ErgunDrag {
    static constexpr std::string_view name = "ergun";
    double beta_over_eps_s(const DragInput& in) const { return ergun_beta_over_eps_s(in); }
    FrozenDrag freeze(const DragInput& in, double vol) const { return ergun_frozen(in, vol); }
};
struct GidaspowDrag {
    static constexpr std::string_view name = "gidaspow";
    double beta_over_eps_s(const DragInput& in) const { return gidaspow_beta_over_eps_s(in); }
    FrozenDrag freeze(const DragInput& in, double vol) const {
        return in.eps_f <= gidaspow_switch ? ergun_frozen(in, vol) : wen_yu_frozen(in, vol);
    }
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

/// The frozen form of a law for one particle of volume vol (in.slip unused).
FrozenDrag freeze_drag(const DragLaw& law, const DragInput& in, double vol);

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
