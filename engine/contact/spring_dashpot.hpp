#pragma once
// Linear spring-dashpot contact with tangential history and Coulomb cap (PHYSICS.md §3.1,
// Hu et al. 2019 eq. 14-19; the same law as LAMMPS gran/hooke/history and MFiX-DEM).
//   f_n = (k_n δ - η_n v_n) n,  η_n = c_n sqrt(m_eff),  c_n = 2 sqrt(k_n) |ln e| / sqrt(π² + ln² e)
//   ξ  <- rotate(ξ) + v_t dt,   f_t = -k_t ξ - η_t v_t,   |f_t| <= μ |f_n|
// n points from j to i; v_t is the tangential velocity of i's contact point relative to j's.
// Every operation is written so that computing (j, i) gives exactly the negated result of
// (i, j) in IEEE arithmetic: the two ranks that hold a cross-rank pair agree bitwise.
#include "base/vec3.hpp"
#include "contact/contact_params.hpp"

#include <cmath>
#include <numbers>

namespace pyrobed::contact {

/// Per material pair, derived once from PairLaw.
struct LawCoefficients {
    double kn = 0, kt = 0;
    double cn = 0; // η_n / sqrt(m_eff), kg^0.5 / s
    double ct = 0; // η_t / sqrt(m_eff)
    double mu = 0;
    double inv_kt = 0; // 1 / k_t (0 when k_t = 0)
    // The collision-time limit (stability.min_tc_steps; docs/light-particles.md): a contact
    // whose m_eff is below m_limit uses the stiffness and damping that give it t_c = t_min
    // with the same e_n (pair_law()). m_limit = 0: no limit.
    double m_limit = 0;    // kg, k_n (π² + ln² e)^-1 t_min²
    double k_per_mass = 0; // K = (π² + ln² e) / t_min², 1/s²: limited k_n = K m_eff
    double cn_per_sqm = 0; // C = 2 |ln e| / t_min, 1/s: limited η_n = C m_eff
    double kt_ratio = 0, ct_ratio = 0; // k_t / k_n, η_t / η_n
};

/// min_tc_s > 0: contacts whose collision time under the law would be shorter than min_tc_s get
/// the stiffness and damping that make it min_tc_s (pair_law()). The law's e_n, k_t / k_n and
/// η_t / η_n are kept. 0: the law as it is.
inline LawCoefficients coefficients(const PairLaw& law, double min_tc_s = 0) {
    const double le = std::abs(std::log(law.restitution));
    const double pi = std::numbers::pi;
    LawCoefficients c;
    c.kn = law.stiffness_n_m;
    c.kt = law.tangential_stiffness_ratio * law.stiffness_n_m;
    c.cn = 2.0 * std::sqrt(c.kn) * le / std::sqrt(pi * pi + le * le);
    c.ct = law.tangential_damping_ratio * c.cn;
    c.mu = law.friction;
    c.inv_kt = c.kt > 0 ? 1.0 / c.kt : 0.0;
    c.kt_ratio = law.tangential_stiffness_ratio;
    c.ct_ratio = law.tangential_damping_ratio;
    if (min_tc_s > 0) {
        // t_c² = m_eff (π² + ln² e) / k_n for this damping (PHYSICS.md §3.1), so t_c = t_min
        // at k_n = K m_eff; the damping ratio η_n / (2 sqrt(k_n m_eff)) = |ln e| / sqrt(π² +
        // ln² e) is e_n's, hence η_n = C m_eff with C = 2 |ln e| / t_min
        c.k_per_mass = (pi * pi + le * le) / (min_tc_s * min_tc_s);
        c.cn_per_sqm = 2.0 * le / min_tc_s;
        c.m_limit = c.kn / c.k_per_mass;
    }
    return c;
}

/// The law of one contact of effective mass m_eff (sqm = sqrt(m_eff)): c itself, or, when
/// m_eff < c.m_limit, the softer law with t_c = t_min and the same e_n:
///   k_n = K m_eff,  η_n = C m_eff (c_n = C sqrt(m_eff)),  k_t = (k_t/k_n) k_n,  η_t = (η_t/η_n)
///   η_n.
/// The outcome of a binary collision under the linear law depends on e_n, μ, k_t/k_n and
/// η_t/η_n only (time scales as 1/sqrt(k_n)): the limit changes the contact's duration and its
/// overlap, not its rebound.
inline LawCoefficients pair_law(const LawCoefficients& c, double m_eff, double sqm) {
    if (!(m_eff < c.m_limit)) return c;
    LawCoefficients l = c;
    l.kn = m_eff * c.k_per_mass;
    l.cn = sqm * c.cn_per_sqm;
    l.kt = c.kt_ratio * l.kn;
    l.ct = c.ct_ratio * l.cn;
    l.inv_kt = l.kt > 0 ? 1.0 / l.kt : 0.0;
    return l;
}

/// Damped collision time t_c = π / sqrt(k_n/m_eff - (η_n/(2 m_eff))²) (PHYSICS.md §3.1) of the
/// law as given (without the collision-time limit).
inline double law_collision_time(const LawCoefficients& c, double m_eff) {
    const double eta = c.cn * std::sqrt(m_eff);
    const double w2 = c.kn / m_eff - (eta / (2 * m_eff)) * (eta / (2 * m_eff));
    return w2 > 0 ? std::numbers::pi / std::sqrt(w2) : INFINITY;
}

/// The collision time of a contact of effective mass m_eff, with the collision-time limit.
inline double collision_time(const LawCoefficients& c, double m_eff) {
    return law_collision_time(pair_law(c, m_eff, std::sqrt(m_eff)), m_eff);
}

struct ContactResult {
    Vec3 force;      // on i (j receives -force)
    Vec3 n_cross_ft; // n × f_t; torque on i is -r_i (n × f_t), on j -r_j (n × f_t)
};

/// One touching contact: the law in its plain scalar form. The pair loop runs its 2-lane form
/// (contact_lanes.hpp) and the wall loop its axis-aligned form (contact_forces.cpp); the tests
/// check the pair loop against this one.
/// d = x_i - x_j, dist = |d| > 0, overlap = r_i + r_j - dist > 0,
/// sqrt_m_eff = sqrt(m_i m_j / (m_i + m_j)) (m_i for a wall).
/// xi: tangential spring displacement (history), updated in place.
inline ContactResult spring_dashpot(const LawCoefficients& c, const Vec3& d, double dist,
                                    double overlap, const Vec3& vr, const Vec3& wr,
                                    double sqrt_m_eff, double dt, Vec3& xi) {
    const double inv = 1.0 / dist;
    const Vec3 n = d * inv;
    const double vnn = dot(vr, n);
    const Vec3 vt = vr - vnn * n;
    const Vec3 vtr = vt - cross(wr, n);
    const double sqm = sqrt_m_eff;
    const double fn = c.kn * overlap - c.cn * sqm * vnn;

    // Rotate the spring into the current tangent plane, keeping its length. The length lost by
    // the projection is (ξ·n)²/|ξ|² (the squared rotation angle of the normal); below 1e-14 it
    // is round-off and the rescale (a division and a square root) is skipped.
    const double mag0 = dot(xi, xi);
    const double along = dot(xi, n);
    if (along * along > 1e-14 * mag0) {
        xi -= along * n;
        const double mag1 = dot(xi, xi);
        if (mag1 > 0) xi *= std::sqrt(mag0 / mag1);
    } else {
        xi -= along * n;
    }
    xi += dt * vtr;

    const double eta_t = c.ct * sqm;
    Vec3 ft = -(c.kt * xi + eta_t * vtr);
    const double ft2 = dot(ft, ft);
    const double fmax = c.mu * std::abs(fn);
    if (ft2 > fmax * fmax) {
        // gross sliding: cap f_t at μ|f_n| and reset the spring to match it
        const double scale = fmax / std::sqrt(ft2);
        ft *= scale;
        xi = -c.inv_kt * (ft + eta_t * vtr);
    }
    return {fn * n + ft, cross(n, ft)};
}

} // namespace pyrobed::contact
