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
};

inline LawCoefficients coefficients(const PairLaw& law) {
    const double le = std::abs(std::log(law.restitution));
    const double pi = std::numbers::pi;
    LawCoefficients c;
    c.kn = law.stiffness_n_m;
    c.kt = law.tangential_stiffness_ratio * law.stiffness_n_m;
    c.cn = 2.0 * std::sqrt(c.kn) * le / std::sqrt(pi * pi + le * le);
    c.ct = law.tangential_damping_ratio * c.cn;
    c.mu = law.friction;
    c.inv_kt = c.kt > 0 ? 1.0 / c.kt : 0.0;
    return c;
}

/// Damped collision time t_c = π / sqrt(k_n/m_eff - (η_n/(2 m_eff))²) (PHYSICS.md §3.1).
inline double collision_time(const LawCoefficients& c, double m_eff) {
    const double eta = c.cn * std::sqrt(m_eff);
    const double w2 = c.kn / m_eff - (eta / (2 * m_eff)) * (eta / (2 * m_eff));
    return w2 > 0 ? std::numbers::pi / std::sqrt(w2) : INFINITY;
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
