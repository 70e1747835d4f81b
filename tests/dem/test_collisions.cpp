// Verification of the contact law through the whole engine (insertion, lists, integrator):
// head-on particle-particle and particle-wall impacts against the analytic solution of the
// linear spring-dashpot (PHYSICS.md §5: v_out/v_in = e_n, contact time = t_c), and oblique wall
// impacts against the impulse solution (gross sliding) and an RK4 solution of the same spring
// equations (sticking).
#include "support/scene.hpp"

#include "simulation/simulation.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace pyrobed;
using pyrobed::testing::Scene;

namespace {

constexpr double pi = std::numbers::pi;

// Independent of the engine's helpers: damped linear oscillator of mass m_eff.
double eta_n(double kn, double e, double meff) {
    const double le = std::log(e);
    return -2.0 * le * std::sqrt(meff * kn) / std::sqrt(pi * pi + le * le);
}
double contact_time(double kn, double e, double meff) {
    const double eta = eta_n(kn, e, meff);
    return pi / std::sqrt(kn / meff - eta * eta / (4 * meff * meff));
}

struct ImpactResult {
    double contact_time;
    Vec3 v_after, omega_after; // particle 1
    Vec3 v2_after;             // particle 2 (pair impacts)
};

// Gap of particle 0 to its partner (particle 1 or the wall z = 0) and the step loop with the
// contact start/end found by linear interpolation of the gap between steps.
template <class GapFn> ImpactResult run_impact(const simulation::Case& c, GapFn gap) {
    simulation::Simulation sim(c, MPI_COMM_SELF);
    sim.setup();
    const auto& p = sim.particles();
    auto index_of = [&](std::uint64_t id) {
        for (std::size_t i = 0; i < p.n_owned(); ++i)
            if (p.id[i] == id) return i;
        return std::size_t(0);
    };
    double g_prev = gap(p, index_of), t_start = -1, t_end = -1;
    for (long k = 0; k < c.time.steps && t_end < 0; ++k) {
        sim.step();
        const double g = gap(p, index_of);
        const double t = sim.time();
        if (t_start < 0 && g_prev > 0 && g <= 0) t_start = t - c.time.dt_s * g / (g - g_prev);
        if (t_start >= 0 && g_prev <= 0 && g > 0) t_end = t - c.time.dt_s * g / (g - g_prev);
        g_prev = g;
    }
    REQUIRE(t_start >= 0);
    REQUIRE(t_end > t_start);
    // a few more steps in free flight, then read the rebound state
    for (int k = 0; k < 5; ++k) sim.step();
    ImpactResult r;
    const std::size_t i0 = index_of(1);
    r.v_after = p.v[i0];
    r.omega_after = p.omega[i0];
    r.contact_time = t_end - t_start;
    if (p.n_owned() > 1) r.v2_after = p.v[index_of(2)];
    return r;
}

struct HeadOn {
    double e_measured, tc_measured, tc_exact;
};

// Two equal spheres approaching along x at ±v.
HeadOn head_on_pair(double e, double steps_per_tc) {
    const double d = 1e-3, rho = 2500, kn = 1600, v = 0.1;
    const double m = rho * pi / 6 * d * d * d;
    const double tc = contact_time(kn, e, m / 2);
    Scene s;
    s.hi[0] = s.hi[1] = s.hi[2] = 0.01;
    s.pair.kn = kn;
    s.pair.e = e;
    s.wall = s.pair;
    s.dt = tc / steps_per_tc;
    s.steps = static_cast<long>(20 * steps_per_tc) + 2000;
    s.skin = 1e-4;
    const double c1[3] = {0.0045, 0.005, 0.005}, c2[3] = {0.0045 + d + 2e-5, 0.005, 0.005};
    const double v1[3] = {v, 0, 0}, v2[3] = {-v, 0, 0};
    s.inserts = testing::one_particle(c1, d, v1) + testing::one_particle(c2, d, v2);
    const auto c = testing::make_case(s);
    auto gap = [&](const particles::ParticleStore& p, auto index_of) {
        return norm(p.x[index_of(1)] - p.x[index_of(2)]) - d;
    };
    const ImpactResult r = run_impact(c, gap);
    const double v_rel_out = r.v2_after.x - r.v_after.x;
    return {v_rel_out / (2 * v), r.contact_time, tc};
}

// One sphere hitting the wall z = 0 with velocity (vt, 0, -vn).
ImpactResult wall_impact(double e, double mu, double vn, double vt, double steps_per_tc,
                         double* tc_exact = nullptr) {
    const double d = 1e-3, rho = 2500, kn = 1600;
    const double m = rho * pi / 6 * d * d * d;
    const double tc = contact_time(kn, e, m);
    if (tc_exact) *tc_exact = tc;
    Scene s;
    s.hi[0] = 0.05;
    s.hi[1] = s.hi[2] = 0.01;
    s.wall.kn = kn;
    s.wall.e = e;
    s.wall.mu = mu;
    s.pair = s.wall;
    s.dt = tc / steps_per_tc;
    s.steps = static_cast<long>(40 * steps_per_tc) + 4000;
    s.skin = 1e-4;
    const double c1[3] = {0.005, 0.005, d / 2 + 2e-5};
    const double v1[3] = {vt, 0, -vn};
    s.inserts = testing::one_particle(c1, d, v1, d + 1e-5);
    const auto c = testing::make_case(s);
    auto gap = [&](const particles::ParticleStore& p, auto) { return p.x[0].z - d / 2; };
    return run_impact(c, gap);
}

} // namespace

TEST_CASE("head-on particle-particle impact: restitution and contact time", "[verification]") {
    // e_n = 0.95 (the paper), 0.9 and 0.7. The error is first order in Δt (the dashpot sees
    // the half-step velocity) and grows with damping: at e_n = 0.5 it is 1.4 % at t_c/50, so
    // strongly damped materials need Δt <= t_c/150 (docs/verification.md).
    for (double e : {0.95, 0.9, 0.7}) {
        const HeadOn h = head_on_pair(e, 50);
        INFO("e_n = " << e << ": measured e = " << h.e_measured << ", t_c = " << h.tc_measured
                      << " s (exact " << h.tc_exact << " s)");
        // 0.5 % on e and 1 % on t_c at Δt = t_c/50 are the accuracy targets; the
        // measured errors are ~1e-3 relative (first order in Δt through the half-step
        // velocity in the dashpot), so the bounds leave a factor ~3 of margin.
        CHECK(h.e_measured == Approx(e).epsilon(0.005));
        CHECK(h.tc_measured == Approx(h.tc_exact).epsilon(0.01));
    }
}

TEST_CASE("head-on wall impact: restitution and contact time", "[verification]") {
    for (double e : {0.95, 0.7}) {
        double tc = 0;
        const ImpactResult r = wall_impact(e, 0.0, 0.1, 0.0, 50, &tc);
        INFO("e_n = " << e << ": measured e = " << r.v_after.z / 0.1 << ", t_c = " << r.contact_time
                      << " (exact " << tc << ")");
        CHECK(r.v_after.z / 0.1 == Approx(e).epsilon(0.005));
        CHECK(r.contact_time == Approx(tc).epsilon(0.01));
    }
}

TEST_CASE("restitution error converges with the time step", "[verification]") {
    // Reported order p from errors at Δt = t_c/N, N = 25, 50, 100, 200; first order is
    // expected (the dashpot uses the half-step velocity), so require p > 0.8.
    const double e = 0.7;
    double prev = 0;
    for (double n : {25.0, 50.0, 100.0, 200.0}) {
        const double err = std::abs(head_on_pair(e, n).e_measured - e);
        if (prev > 0) {
            const double order = std::log2(prev / err);
            WARN("restitution error at dt = t_c/" << n << ": " << err << ", observed order "
                                                  << order);
            CHECK(order > 0.8);
        } else {
            WARN("restitution error at dt = t_c/" << n << ": " << err);
        }
        prev = err;
    }
}

TEST_CASE("oblique wall impact, gross sliding: impulse solution", "[verification]") {
    // v_t = 5 v_n and μ = 0.1: the contact slides from the first instant (|η_t v_t| > μ|f_n|),
    // so Δv_t = μ (1 + e) v_n and Δω = 5 Δv_t / (2 r) (PHYSICS.md §3.1, rigid-body impulse).
    const double e = 0.95, mu = 0.1, vn = 0.1, vt = 0.5, r = 0.5e-3;
    const ImpactResult res = wall_impact(e, mu, vn, vt, 50);
    const double dvt = mu * (1 + e) * vn;
    INFO("v_t after " << res.v_after.x << " (impulse " << vt - dvt << "), omega_y "
                      << res.omega_after.y << " (impulse " << 5 * dvt / (2 * r) << ")");
    // 1 %: the impulse solution ignores the small attractive tail of the dashpot force at
    // separation (|f_n| vs f_n differ by ~0.3 % of the impulse at e = 0.95) and the O(Δt)
    // integration error (~0.2 %).
    CHECK(vt - res.v_after.x == Approx(dvt).epsilon(0.01));
    CHECK(res.omega_after.y == Approx(5 * dvt / (2 * r)).epsilon(0.01));
    CHECK(res.v_after.z / vn == Approx(e).epsilon(0.005));
}

namespace {
// RK4 of the same spring equations in the x-z plane (particle on the wall z = 0), fine step.
// State: z, vz, vx, ω_y, ξ (tangential spring). Reference for the sticking regime.
struct Rk4Result {
    double vx, wy;
    double capped_fraction; // fraction of the contact time spent at the Coulomb cap
};
Rk4Result rk4_wall_contact(double e, double mu, double vn, double vt, double kt_ratio,
                           double etat_ratio) {
    const double d = 1e-3, r = d / 2, rho = 2500, kn = 1600;
    const double m = rho * pi / 6 * d * d * d, inertia = 0.4 * m * r * r;
    const double kt = kt_ratio * kn, etan = eta_n(kn, e, m), etat = etat_ratio * etan;
    // tangential force with the Coulomb cap
    auto tangential = [&](const std::array<double, 5>& s, bool* capped) {
        const double fn = kn * (r - s[0]) - etan * s[1];
        const double vtr = s[2] - r * s[3];
        double ft = -kt * s[4] - etat * vtr;
        const double cap = mu * std::abs(fn);
        *capped = std::abs(ft) > cap;
        if (*capped) ft = std::copysign(cap, ft);
        return ft;
    };
    auto rhs = [&](const std::array<double, 5>& s) {
        bool capped = false;
        const double fn = kn * (r - s[0]) - etan * s[1];
        const double ft = tangential(s, &capped);
        const double vtr = s[2] - r * s[3];
        return std::array<double, 5>{s[1], fn / m, ft / m, -r * ft / inertia, capped ? 0.0 : vtr};
    };
    std::array<double, 5> s{r, -vn, vt, 0, 0};
    const double h = contact_time(kn, e, m) / 20000;
    long steps = 0, capped_steps = 0;
    while (true) {
        const auto k1 = rhs(s);
        std::array<double, 5> t;
        for (int i = 0; i < 5; ++i) t[i] = s[i] + 0.5 * h * k1[i];
        const auto k2 = rhs(t);
        for (int i = 0; i < 5; ++i) t[i] = s[i] + 0.5 * h * k2[i];
        const auto k3 = rhs(t);
        for (int i = 0; i < 5; ++i) t[i] = s[i] + h * k3[i];
        const auto k4 = rhs(t);
        for (int i = 0; i < 5; ++i) s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        bool capped = false;
        const double ft = tangential(s, &capped);
        if (capped) { // sliding: the spring is held at the length that gives the capped force
            s[4] = -(ft + etat * (s[2] - r * s[3])) / kt;
            ++capped_steps;
        }
        ++steps;
        if (s[0] > r) break; // separated
    }
    return {s[2], s[3], static_cast<double>(capped_steps) / static_cast<double>(steps)};
}
} // namespace

TEST_CASE("oblique wall impact, sticking: RK4 solution of the same spring equations",
          "[verification]") {
    // μ = 1 and v_t = 0.1 v_n: the tangential spring sticks for most of the contact and
    // rebounds (the contact point reverses); only near separation, where f_n -> 0, does the
    // cap act. Reference: classical RK4 of the same ODEs with the same Coulomb cap (spring
    // held at the capped length while sliding), h = t_c/20000 (its own error << 1e-6).
    const double e = 0.8, mu = 1.0, vn = 0.1, vt = 0.01, r = 0.5e-3;
    const Rk4Result ref = rk4_wall_contact(e, mu, vn, vt, 2.0 / 7.0, 0.5);
    INFO("fraction of the contact at the Coulomb cap: " << ref.capped_fraction);
    REQUIRE(ref.capped_fraction < 0.2); // sticking regime
    const ImpactResult res = wall_impact(e, mu, vn, vt, 50);
    INFO("v_x " << res.v_after.x << " (RK4 " << ref.vx << "), omega_y " << res.omega_after.y
                << " (RK4 " << ref.wy << ")");
    // 1 % of the incoming tangential scale v_t (resp. v_t/r): O(Δt) error of the explicit
    // scheme at Δt = t_c/50.
    CHECK(std::abs(res.v_after.x - ref.vx) < 0.01 * vt);
    CHECK(std::abs(res.omega_after.y - ref.wy) < 0.01 * vt / r);
}
