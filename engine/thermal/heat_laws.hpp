#pragma once
// Particle heat-transfer laws (PHYSICS.md §3.4; Hu et al. 2019 eq. 24-35): small pure kernels,
// SI units, no state. The derivations, sources, accuracy and cost are in docs/heat-transfer.md.
//
//   convection   q_i = h A_i (T_f - T_i),  h A_i = π Nu k_f d_p,  Nu from Gunn (1978)
//   contact      q_i = H (T_j - T_i),      H = 4 k_i k_j/(k_i + k_j) R_c  (Batchelor & O'Brien
//                                           1977 as modified in MFiX-DEM), R_c at the
//                                           soft-spring-corrected centre distance
//   gas lens     q_i = G (T_j - T_i),      G = k_f ∫ 2π r dr / max(gap(r), s_min)  (Rong & Horio
//                                           1999), evaluated in closed form
//
// Symmetry: a pair kernel gives the same bits for (i, j) and (j, i). Every pair kernel orders
// its arguments first (r_k = max, r_l = min; k by value) and computes from the ordered values
// only, so two ranks that evaluate a cross-rank pair in opposite orders agree exactly and the
// heat q_i = -q_j is conserved to the last bit.
//
// Preconditions are stated per kernel and checked by PYROBED_ASSERT in debug builds; the
// release pair loop does not check. Case-file values are checked by the case schema (ranges
// of the [heat] and [[materials]] keys). Outside their preconditions the kernels stay finite
// (documented per kernel).
#include "base/error.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pyrobed::thermal {

// ---- heat capacity ----

/// Heat capacity of a reacting biomass particle from its composition (PHYSICS.md §3.4-3.5,
/// docs/chemistry.md "Heat capacity"), J/K:
///   C = (M_cellulose + M_active) c_p,wood + M_char c_p,char
/// (active cellulose keeps the virgin material's c_p; the paper: cellulose 2300, char 1100
/// J/kg/K). Masses in kg (>= 0), c_p in J/(kg K) (> 0).
inline double composition_heat_capacity(double cellulose, double active, double char_mass,
                                        double cp_wood, double cp_char) {
    return (cellulose + active) * cp_wood + char_mass * cp_char;
}

// ---- convection ----

/// gunn_nusselt() with Pr^⅓ given (a gas of uniform properties computes it once): Re^0.7 as
/// Re^0.2 Re^0.5, one pow and one square root per call.
inline double gunn_nusselt_cbrt_pr(double eps_f, double re, double pr_third) {
    const double re02 = std::pow(re, 0.2);
    const double re07 = re02 * std::sqrt(re);
    const double a = 7.0 - 10.0 * eps_f + 5.0 * eps_f * eps_f;
    const double b = 1.33 - 2.4 * eps_f + 1.2 * eps_f * eps_f;
    return a * (1.0 + 0.7 * re02 * pr_third) + b * re07 * pr_third;
}

/// Gunn (1978) Nusselt number of a particle in a bed (PHYSICS.md §3.4, Hu et al. eq. 25):
///   Nu = (7 - 10 ε_f + 5 ε_f²)(1 + 0.7 Re^0.2 Pr^⅓) + (1.33 - 2.4 ε_f + 1.2 ε_f²) Re^0.7 Pr^⅓
/// eps_f: gas volume fraction at the particle, (0, 1]; re: particle Reynolds number
/// ε_f ρ_f d_p |u_f - v| / μ_f (with ε_f, as Hu et al. and MFiX's two-fluid model; the caller
/// forms it), >= 0; pr: gas Prandtl number c_p μ / k_f, > 0. Dimensionless. Re -> 0 gives
/// 7 - 10 ε_f + 5 ε_f² (2 at ε_f = 1).
inline double gunn_nusselt(double eps_f, double re, double pr) {
    PYROBED_ASSERT(eps_f > 0.0 && eps_f <= 1.0 && re >= 0.0 && pr > 0.0,
                   "gunn_nusselt: eps_f " << eps_f << ", re " << re << ", pr " << pr);
    return gunn_nusselt_cbrt_pr(eps_f, re, std::cbrt(pr));
}
/// Gas-particle conductance h A = Nu k_f / d_p · π d_p² = π Nu k_f d_p, W/K
/// (q_i = h A (T_f - T_i)). nu: Nusselt number; k_f: gas conductivity, W/m/K; d_p: diameter, m.
inline double convective_conductance(double nu, double k_f, double d_p) {
    return std::numbers::pi * nu * k_f * d_p;
}

// ---- contact conduction ----

/// Radius R_c of the circle where two spheres of radii r_i, r_j with centres l apart intersect
/// (Batchelor & O'Brien contact radius), m:
///   R_c = sqrt(r_k² - ((r_k² - r_l² + l²)/(2l))²),  r_k = max(r_i, r_j), r_l = min,
/// evaluated in the factored form free of cancellation at small overlap,
///   R_c² = (r_k + r_l - l)(r_k + r_l + l)(l - r_k + r_l)(l + r_k - r_l) / (4 l²).
/// Preconditions: r_i, r_j > 0, r_k - r_l < l. Returns 0 when l >= r_i + r_j (apart) and when
/// l <= r_k - r_l (one sphere inside the other: no circle).
inline double contact_radius(double r_i, double r_j, double l) {
    PYROBED_ASSERT(r_i > 0.0 && r_j > 0.0 && l > 0.0,
                   "contact_radius: r_i " << r_i << " m, r_j " << r_j << " m, l " << l << " m");
    const double rk = std::max(r_i, r_j);
    const double rl = std::min(r_i, r_j);
    const double sum = rk + rl;
    const double diff = rk - rl;
    if (!(l < sum) || !(l > diff)) return 0.0;
    return std::sqrt((sum - l) * (sum + l) * (l - diff) * (l + diff)) / (2.0 * l);
}

/// Effective Young's modulus of a contact (Hertz), Pa:
///   E* = E_i E_j / (E_i (1 - ν_j²) + E_j (1 - ν_i²))  (= 1 / ((1-ν_i²)/E_i + (1-ν_j²)/E_j)).
/// e_*: Young's moduli, Pa, > 0; nu_*: Poisson ratios in (-1, 0.5). Symmetric bitwise (IEEE
/// + and * commute).
inline double effective_youngs_modulus(double e_i, double nu_i, double e_j, double nu_j) {
    return e_i * e_j / (e_i * (1.0 - nu_j * nu_j) + e_j * (1.0 - nu_i * nu_i));
}

/// Hertz stiffness K_H = 4/3 E* sqrt(R*), R* = r_i r_j/(r_i + r_j), N/m^1.5 (the Hertz normal
/// force is K_H δ^1.5).
inline double hertz_stiffness(double r_i, double r_j, double e_star) {
    const double rk = std::max(r_i, r_j);
    const double rl = std::min(r_i, r_j);
    return 4.0 / 3.0 * e_star * std::sqrt(rk * rl / (rk + rl));
}

/// Soft-spring correction of the centre distance for the contact radius (Hu et al. eq. 34-35
/// in the form of MFiX-DEM, PHYSICS.md §3.4), m. The linear spring k_n (N/m) overlaps by
/// δ = r_i + r_j - l under the force k_n δ; real (Hertzian) spheres of effective modulus
/// e_star (Pa) carry that force at the overlap δ_0 = (k_n δ / K_H)^(2/3), K_H = hertz_stiffness;
/// the contact radius then uses l_corr = r_i + r_j - δ_0. Returns l unchanged when the
/// spheres do not overlap (δ <= 0). Preconditions: r_i, r_j, k_n, e_star > 0.
inline double soft_spring_distance(double r_i, double r_j, double l, double k_n, double e_star) {
    PYROBED_ASSERT(r_i > 0.0 && r_j > 0.0 && k_n > 0.0 && e_star > 0.0,
                   "soft_spring_distance: r_i " << r_i << " m, r_j " << r_j << " m, k_n " << k_n
                                                << " N/m, E* " << e_star << " Pa");
    const double rk = std::max(r_i, r_j);
    const double rl = std::min(r_i, r_j);
    const double sum = rk + rl;
    const double delta = sum - l;
    if (!(delta > 0.0)) return l;
    const double ratio = k_n * delta / hertz_stiffness(rk, rl, e_star); // δ_0^1.5, m^1.5
    return sum - std::cbrt(ratio * ratio);
}

/// Contact conductance H = 4 k_i k_j/(k_i + k_j) R_c, W/K (q_i = H (T_j - T_i)); k_*: solid
/// conductivities, W/m/K, > 0; r_c: contact radius, m (0 when apart).
inline double contact_conductance(double k_i, double k_j, double r_c) {
    const double kk = std::max(k_i, k_j);
    const double kl = std::min(k_i, k_j);
    return 4.0 * (kk * kl) / (kk + kl) * r_c;
}

// ---- particle-fluid-particle conduction through the gas lens ----

/// The largest centre distance at which PFP conduction acts, r_lens + r_l with
/// r_lens = lens_factor · r_k, m. Beyond it the lens around the larger particle does not reach
/// the smaller one.
inline double pfp_range(double r_i, double r_j, double lens_factor) {
    return lens_factor * std::max(r_i, r_j) + std::min(r_i, r_j);
}

/// Rong & Horio (1999) particle-fluid-particle conductance, W/K (q_i = G (T_j - T_i)):
///   G = k_f ∫_{R_in}^{R_out} 2π r dr / max(l - sqrt(r_i² - r²) - sqrt(r_j² - r²), s_min)
/// over the part of the smaller sphere's near surface inside the gas lens of radius
/// r_lens = lens_factor · r_k around the larger one: R_out = radius of the circle where the
/// lens meets the smaller sphere, R_in = 0 apart and R_c (contact_radius) touching. Zero when
/// l >= pfp_range. Closed form, no quadrature (derivation: docs/heat-transfer.md, "PFP closed
/// form"): in terms of the gap t = l - A, A = sqrt(r_k² - r²) + sqrt(r_l² - r²),
///   π r² = (π/4)(2(r_k² + r_l²) - A² - D²/A²),  D = r_k² - r_l²,
///   G/(π k_f) = [u(t_*) - u(t_in)]/s_min + ½ [P ln(t_out/t_*) - Δt (1 + D² Q)],
///   P = (l⁴ - D²)/l³,  Q = (A_* + A_out)/(2 l A_*² A_out²) + 1/(l² A_* A_out) + ln(A_*/A_out)/(l³
///   Δt)
/// with t_* = max(t_in, min(s_min, t_out)) where the gap reaches s_min and Δt = t_out - t_*.
/// r_*: radii, m, > 0; l: centre distance, m; k_f: gas conductivity, W/m/K; lens_factor >= 1
/// (1.04 in the paper); s_min: the smallest gap conducted across, m, > 0.
/// Precondition (pfp_geometry_valid): the lens circle lies on the near hemisphere of the
/// smaller sphere, l² >= r_lens² - r_l² (true for every overlap below ~70 % of r_l at the
/// paper's radii); beyond it R_out is taken at that hemisphere's equator (finite, continuous).
inline double pfp_conductance(double r_i, double r_j, double l, double k_f, double lens_factor,
                              double s_min) {
    PYROBED_ASSERT(r_i > 0.0 && r_j > 0.0 && l > 0.0 && k_f >= 0.0 && lens_factor >= 1.0 &&
                       s_min > 0.0,
                   "pfp_conductance: r_i " << r_i << " m, r_j " << r_j << " m, l " << l
                                           << " m, k_f " << k_f << " W/m/K, lens factor "
                                           << lens_factor << ", s_min " << s_min << " m");
    const double rk = std::max(r_i, r_j);
    const double rl = std::min(r_i, r_j);
    const double r_lens = lens_factor * rk;
    if (!(l < r_lens + rl)) return 0.0;
    const double sum = rk + rl;
    const double d = (rk - rl) * sum; // D = r_k² - r_l² >= 0
    // The lens circle on the smaller sphere: b_out = distance of its plane from the smaller
    // centre (towards the larger), r_l - b_out factored (small near the lens edge).
    double rl_minus_b = (r_lens + rl - l) * (r_lens - rl + l) / (2.0 * l);
    double b_out = rl - rl_minus_b;
    const bool beyond_equator = b_out < 0.0; // outside the precondition
    if (beyond_equator) {
        b_out = 0.0;
        rl_minus_b = rl;
    }
    const double u_out = rl_minus_b * (rl + b_out); // R_out²
    const double a_out = std::sqrt(b_out * b_out + d);
    const double a_sum_out = a_out + b_out; // A at R_out
    // gap at R_out: t_out = (l - b_out) - a_out = (r_lens² - r_k²)/(l - b_out + a_out)
    const double t_out =
        beyond_equator ? l - a_out : (r_lens - rk) * (r_lens + rk) / (l - b_out + a_out);
    // inner end: the axis when apart (A = r_k + r_l), the contact circle when touching (A = l)
    const bool touching = l < sum;
    const double t_in = touching ? 0.0 : l - sum;
    const double a_sum_in = touching ? l : sum;
    if (!(t_out > t_in)) return 0.0;

    // Where the gap is below s_min the integrand is 2π r / s_min: π Δ(r²)/s_min, with
    // Δ(r²) between A_1 > A_2 = (A_1 - A_2)(A_1 + A_2)/4 (1 - D²/(A_1² A_2²)).
    double flat = 0.0;
    double t_star = t_in;
    double a_sum_star = a_sum_in;
    if (t_in < s_min) {
        t_star = std::min(s_min, t_out);
        a_sum_star = t_star == t_out ? a_sum_out : l - s_min;
        const double aa = a_sum_in * a_sum_star;
        flat = (t_star - t_in) * (a_sum_in + a_sum_star) / 4.0 * ((aa - d) * (aa + d)) / (aa * aa) /
               s_min;
    }
    // The rest, ∫ du/t for u = r² from t_* to t_out, in closed form.
    double curved = 0.0;
    if (t_star < t_out) {
        // Δt from Δu when the lower end is the axis (no cancellation as l -> the lens edge):
        // t(u) - t(0) = u (1/(r_k + a) + 1/(r_l + b))
        const double dt = t_star == t_in && !touching
                              ? u_out * (1.0 / (rk + a_out) + 1.0 / (rl + b_out))
                              : t_out - t_star;
        const double l2 = l * l;
        const double l3 = l2 * l;
        const double p = (l2 - d) * (l2 + d) / l3;
        // q enters as D² q: between spheres of one size (D = 0, the sand bed's pairs) it adds
        // exactly nothing, and its log1p is skipped (the same bits for a finite q)
        double d2q = 0.0;
        if (d != 0.0) {
            const double a1 = a_sum_star;
            const double a2 = a_sum_out;
            const double q = (a1 + a2) / (2.0 * l * (a1 * a1) * (a2 * a2)) + 1.0 / (l2 * a1 * a2) +
                             std::log1p(dt / a2) / (l3 * dt);
            d2q = d * d * q;
        }
        curved = 0.5 * (p * std::log1p(dt / t_star) - dt * (1.0 + d2q));
    }
    return std::numbers::pi * k_f * (flat + curved);
}

/// The precondition of pfp_conductance: l >= r_k - r_l and l² >= r_lens² - r_l² (the lens
/// circle on the near hemisphere of the smaller sphere), or l beyond pfp_range.
inline bool pfp_geometry_valid(double r_i, double r_j, double l, double lens_factor) {
    const double rk = std::max(r_i, r_j);
    const double rl = std::min(r_i, r_j);
    const double r_lens = lens_factor * rk;
    return !(l < r_lens + rl) || (l > rk - rl && l * l >= (r_lens - rl) * (r_lens + rl));
}

} // namespace pyrobed::thermal
