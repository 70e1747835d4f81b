// Char-sand collision harness (docs/light-particles.md): one light particle (fresh cellulose,
// or its char at the end of conversion, Di Blasi patterns 1 and 4) against one sand grain, with
// the engine's contact kernel (contact::spring_dashpot, contact::pair_law) and the engine's
// velocity Verlet (dashpot at the half-step velocity), under each remedy for short contacts:
//   none      the law as given at Δt = 1e-6 s (the status quo)
//   soften N  per-pair stiffness: contacts with t_c < N Δt get k_n, η_n for t_c = N Δt, e_n kept
//   dt/N      a global step Δt = t_c / N of this pair (cost ∝ 1/Δt on every particle)
//   subcycle  the light particle's contact integrated with M = ceil(N Δt / t_c) sub-steps of
//             Δt / M, the sand moving on its half-step velocity, its reaction the mean force
// Head-on impacts give the restitution against the analytic e_n and the contact time against
// the analytic t_c of the law used; oblique impacts (45°, μ = 0.1, spin) give the relative
// velocity after the impact against a converged solution of the original law (Δt = t_c/4000).
// Each number is the worst over 32 phases of the first touch between two steps and the speeds
// 0.1, 0.3, 1 m/s.
// `--pair-loop` instead times the engine's pair loop (contact::add_pair_forces, the two-material
// path of the paper bed) on a jittered sand lattice with and without light particles, with the
// collision-time limit off and on: the run-time cost of the per-pair softening.
// Build: cmake --build build --target bench_char_contact; run: bench_char_contact [--pair-loop]
#include "contact/contact_forces.hpp"
#include "contact/spring_dashpot.hpp"
#include "particles/neighbor_list.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <random>
#include <string>
#include <vector>

using namespace pyrobed;
using contact::LawCoefficients;

namespace {

constexpr double pi = std::numbers::pi;
constexpr double dt_paper = 1e-6; // s, the paper's DEM step
constexpr double e_n = 0.95;

struct Body {
    double m = 0, r = 0, inv_i = 0;
    Vec3 x, v, w, f, t;
};

Body sphere(double d, double rho) {
    Body b;
    b.r = d / 2;
    b.m = rho * pi / 6 * d * d * d;
    b.inv_i = 1.0 / (0.4 * b.m * b.r * b.r);
    return b;
}

struct Remedy {
    std::string name;
    double dt = dt_paper;
    double min_tc_s = 0; // per-pair softening
    int substeps = 1;    // of the light particle's contact
};

struct Outcome {
    double e = 0;            // -v_n after / v_n before (head-on)
    double contact_time = 0; // s, from the gap interpolated between (sub-)steps
    double max_overlap = 0;  // m
    double energy_ratio = 0; // kinetic energy after / before, centre-of-mass frame
    Vec3 vr_after;           // relative velocity after
    long force_evaluations = 0;
};

/// One impact: light body 1 against heavy body 2, relative velocity v at angle theta to the
/// line of centres at the first touch, spin w1 of the light body; first touch at (3 + phase)
/// outer steps.
Outcome collide(Body a, Body b, const LawCoefficients& law, const Remedy& rem, double v,
                double theta, double phase, const Vec3& w1) {
    const Vec3 n0{1, 0, 0};
    const Vec3 vr{-v * std::cos(theta), 0, v * std::sin(theta)};
    const double mt = a.m + b.m;
    a.v = (b.m / mt) * vr;
    b.v = -(a.m / mt) * vr;
    a.w = w1;
    const double t_pre = (3 + phase) * rem.dt;
    b.x = Vec3{};
    a.x = (a.r + b.r) * n0 - t_pre * vr;
    const auto kinetic = [&] {
        return 0.5 * a.m * dot(a.v, a.v) + 0.5 * b.m * dot(b.v, b.v) +
               0.5 / a.inv_i * dot(a.w, a.w) + 0.5 / b.inv_i * dot(b.w, b.w);
    };
    const double ke0 = kinetic();
    const double sqm = std::sqrt(a.m * b.m / mt);
    const LawCoefficients c = contact::pair_law(law, a.m * b.m / mt, sqm);
    Outcome out;
    Vec3 xi{};
    const int M = rem.substeps;
    const double h = rem.dt / M;
    double gap_prev = norm(a.x - b.x) - a.r - b.r, t = 0, t_start = -1, t_end = -1;
    int after = 0;
    for (long step = 0; step < 1000000 && after < 3; ++step) {
        // sand: opening half kick with the mean reaction of the last step, drift
        b.v += 0.5 * rem.dt / b.m * b.f;
        b.w += 0.5 * rem.dt * b.inv_i * b.t;
        const Vec3 xb0 = b.x;
        b.x += rem.dt * b.v;
        Vec3 fb{}, tb{};
        for (int s = 0; s < M; ++s) {
            a.v += 0.5 * h / a.m * a.f;
            a.w += 0.5 * h * a.inv_i * a.t;
            a.x += h * a.v;
            const Vec3 xb = M == 1 ? b.x : xb0 + (double(s + 1) / M * rem.dt) * b.v;
            const Vec3 d = a.x - xb;
            const double dist = norm(d), overlap = a.r + b.r - dist;
            t += h;
            a.f = a.t = Vec3{};
            if (overlap > 0) {
                const auto res = contact::spring_dashpot(c, d, dist, overlap, a.v - b.v,
                                                         a.r * a.w + b.r * b.w, sqm, h, xi);
                ++out.force_evaluations;
                a.f = res.force;
                a.t = -a.r * res.n_cross_ft;
                fb -= (1.0 / M) * res.force;
                tb -= (b.r / M) * res.n_cross_ft;
                out.max_overlap = std::max(out.max_overlap, overlap);
            } else {
                xi = Vec3{};
            }
            a.v += 0.5 * h / a.m * a.f;
            a.w += 0.5 * h * a.inv_i * a.t;
            const double gap = -overlap;
            if (t_start < 0 && gap_prev > 0 && gap <= 0) t_start = t - h * gap / (gap - gap_prev);
            if (t_start >= 0 && t_end < 0 && gap_prev <= 0 && gap > 0)
                t_end = t - h * gap / (gap - gap_prev);
            gap_prev = gap;
        }
        b.f = fb;
        b.t = tb;
        b.v += 0.5 * rem.dt / b.m * b.f;
        b.w += 0.5 * rem.dt * b.inv_i * b.t;
        if (t_end > 0) ++after;
    }
    out.contact_time = t_end - t_start;
    out.vr_after = a.v - b.v;
    out.e = -dot(out.vr_after, n0) / dot(vr, n0);
    out.energy_ratio = kinetic() / ke0;
    return out;
}

struct Light {
    const char* name;
    double d, rho; // the char keeps the pattern's diameter; its density follows from the mass
};

/// Seconds per call of add_pair_forces (minimum over rounds, the variants run alternately) on
/// n_side^3 sand grains on a jittered lattice (spacing 0.995 d: ~3 touching neighbours each)
/// and n_light char particles (pattern 4, 2.3 % of the fresh mass) each touching one grain.
void time_pair_loop(int only) {
    const int n_side = 28; // 21,952 grains
    const double d = 520e-6, a = 0.995 * d, rho = 2649;
    const double m_sand = rho * pi / 6 * d * d * d;
    const double d_char = std::cbrt(0.023) * 0.4e-3, m_char = 0.023 * 600 * pi / 6 * 0.064e-9;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<contact::PairLaw> laws;
    for (const char* x : {"sand", "char"})
        for (const char* y : {"sand", "char"})
            laws.push_back({x, y, 1600, e_n, 0.1, 2.0 / 7.0, 0.5, ""});
    const std::vector<std::string> names{"sand", "char"};
    struct Variant {
        const char* name = "";
        int n_light = 0;
        double min_tc_s = 0;
        particles::ParticleStore p;
        particles::NeighborList list;
        contact::ContactModel model;
        contact::PairHistory shear;
        double best = 1e30;
        double contacts = 0;
    };
    Variant vs[4];
    const std::pair<const char*, int> what[4] = {{"sand only, limit off", 0},
                                                 {"sand only, limit on (no pair softened)", 0},
                                                 {"+ 0.4 % char, limit off (unresolved)", 88},
                                                 {"+ 0.4 % char, limit on (char softened)", 88}};
    for (int k = 0; k < 4; ++k) {
        vs[k].name = what[k].first;
        vs[k].n_light = what[k].second;
        vs[k].min_tc_s = k % 2 ? 10 * dt_paper : 0.0;
    }
    for (auto& v : vs) {
        std::mt19937_64 r2(11);
        std::uint64_t id = 1;
        for (int i = 0; i < n_side; ++i)
            for (int j = 0; j < n_side; ++j)
                for (int k = 0; k < n_side; ++k) {
                    const Vec3 x{a * (i + 0.5) + 0.01 * d * u(r2), a * (j + 0.5) + 0.01 * d * u(r2),
                                 a * (k + 0.5) + 0.01 * d * u(r2)};
                    const Vec3 vel{0.1 * u(r2), 0.1 * u(r2), 0.1 * u(r2)};
                    v.p.add(id++, 0, d / 2, m_sand, x, vel);
                }
        for (int c = 0; c < v.n_light; ++c) {
            const auto host = static_cast<std::size_t>(c * 241 % (n_side * n_side * n_side));
            Vec3 dir{u(rng), u(rng), u(rng)};
            dir = (1.0 / norm(dir)) * dir;
            const Vec3 x = v.p.x[host] + (0.5 * (d + d_char) - 1e-6) * dir;
            v.p.add(id++, 1, d_char / 2, m_char, x, Vec3{0.5 * u(rng), 0, 0});
        }
        v.p.set_owned(v.p.n_local());
        const double side = a * n_side + d;
        v.list.build(v.p, 50e-6, {-d, -d, -d}, {side, side, side}, d + 50e-6);
        v.model = contact::ContactModel::build(names, laws, v.min_tc_s);
        v.shear.xi.assign(v.list.n_pairs(), Vec3{});
        v.shear.touching.assign(v.list.n_pairs(), 0);
    }
    const int rounds = only >= 0 ? 1 : 1000, calls = 2; // short rounds: the min dodges the load
    for (int round = 0; round < rounds; ++round)
        for (auto& v : vs) {
            if (only >= 0 && &v - vs != only) continue;
            contact::ContactStats st;
            const auto t0 = std::chrono::steady_clock::now();
            for (int rep = 0; rep < calls; ++rep) {
                st = {};
                contact::add_pair_forces(v.p, v.list, v.model, v.shear, dt_paper, st, false);
            }
            const double s =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                calls;
            v.best = std::min(v.best, s);
            v.contacts = st.contacts;
        }
    std::printf("pair loop, %d grains (+ char), minimum over 1000 alternating rounds of 2 calls\n",
                n_side * n_side * n_side);
    for (const auto& v : vs)
        std::printf("  %-48s %8.0f contacts  %8.3f ms/call  %6.3f x the first\n", v.name,
                    v.contacts, 1e3 * v.best, v.best / vs[0].best);
}

} // namespace

int main(int argc, char** argv) {
    if (argc > 1 && std::strcmp(argv[1], "--pair-loop") == 0) {
        // --pair-loop K: variant K only, one round (for valgrind --tool=callgrind)
        time_pair_loop(argc > 2 ? std::atoi(argv[2]) : -1);
        return 0;
    }
    const Body sand = sphere(520e-6, 2649);
    const Body fresh = sphere(0.4e-3, 600);
    // char at the end of conversion: 2.3 % of the initial mass (PHYSICS.md §3.6)
    const double m_char = 0.023 * fresh.m;
    const double d4 = std::cbrt(0.023) * 0.4e-3; // pattern 4: constant density
    const std::vector<Light> lights = {
        {"fresh cellulose", 0.4e-3, 600},
        {"char, pattern 1", 0.4e-3, m_char / (pi / 6 * 0.064e-9)},
        {"char, pattern 4", d4, 600},
    };
    contact::PairLaw pl{"light", "sand", 1600, e_n, 0.1, 2.0 / 7.0, 0.5, ""};
    const LawCoefficients law = contact::coefficients(pl);
    const double speeds[] = {0.1, 0.3, 1.0};
    constexpr int n_phase = 32;

    std::printf("light particle vs sand (d 520 um, 2649 kg/m3): k_n 1600 N/m, e_n %.2f, mu 0.1,"
                " dt %.0e s\n",
                e_n, dt_paper);
    std::printf("worst over speeds 0.1, 0.3, 1 m/s and %d contact phases\n\n", n_phase);
    std::printf("%-16s %-12s %9s %8s %11s %9s %10s %10s %9s %9s %s\n", "particle", "remedy",
                "dt [s]", "tc/dt", "|e-e_n|/e_n", "E_after", "tc_meas/tc", "overlap/d", "obl. err",
                "evals", "cost");
    for (const auto& lt : lights) {
        Body light = sphere(lt.d, lt.rho);
        const double meff = light.m * sand.m / (light.m + sand.m);
        const double tc = contact::collision_time(law, meff); // no limit in `law`
        std::vector<Remedy> remedies = {{"none"}};
        for (double N : {5.0, 10.0, 20.0})
            remedies.push_back({"soften " + std::to_string(int(N)), dt_paper, N * dt_paper, 1});
        if (tc < 10 * dt_paper) {
            remedies.push_back({"dt = tc/10", tc / 10, 0, 1});
            const int M = static_cast<int>(std::ceil(10 * dt_paper / tc));
            remedies.push_back({"subcycle " + std::to_string(M), dt_paper, 0, M});
        }
        for (const auto& rem : remedies) {
            const LawCoefficients used = contact::coefficients(pl, rem.min_tc_s);
            const double tc_used = contact::collision_time(used, meff);
            // converged references of the original law for the oblique impacts
            double e_err = 0, e_max = 0, tc_err = 0, ov = 0, obl = 0;
            long evals = 0;
            for (double v : speeds) {
                const Remedy ref{"ref", tc / 4000, 0, 1};
                const Vec3 spin{0, 2000, 0};
                const Outcome o_ref = collide(light, sand, law, ref, v, pi / 4, 0.5, spin);
                for (int k = 0; k < n_phase; ++k) {
                    const double ph = double(k) / n_phase; // 0 = the first touch at a step
                    const Outcome o = collide(light, sand, used, rem, v, 0, ph, {});
                    e_err = std::max(e_err, std::abs(o.e - e_n) / e_n);
                    e_max = std::max(e_max, o.energy_ratio);
                    tc_err = std::max(tc_err, std::abs(o.contact_time / tc_used - 1));
                    ov = std::max(ov, o.max_overlap / lt.d);
                    evals = std::max(evals, o.force_evaluations);
                    const Outcome q = collide(light, sand, used, rem, v, pi / 4, ph, spin);
                    obl = std::max(obl, norm(q.vr_after - o_ref.vr_after) / v);
                }
            }
            std::string cost = "1";
            if (rem.dt < dt_paper) {
                char b[64];
                std::snprintf(b, sizeof b, "x%.1f all particles", dt_paper / rem.dt);
                cost = b;
            } else if (rem.substeps > 1) {
                cost = "+" + std::to_string(rem.substeps - 1) + " evals/step per light contact";
            }
            std::printf("%-16s %-12s %9.3g %8.3g %11.2e %9.4f %10.3f %10.2e %9.2e %9ld %s\n",
                        lt.name, rem.name.c_str(), rem.dt, tc_used / rem.dt, e_err, e_max,
                        1 + tc_err, ov, obl, evals, cost.c_str());
        }
        std::printf("  (%s: m = %.4g kg, m_eff = %.4g kg, t_c of the law = %.4g s = %.3g dt; "
                    "e_n^2 = %.4f)\n\n",
                    lt.name, light.m, meff, tc, tc / dt_paper, e_n * e_n);
    }
    return 0;
}
