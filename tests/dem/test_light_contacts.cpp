// Light particles against stiff ones (docs/light-particles.md): the collision-time limit
// (stability.min_tc_steps, contact::pair_law) and the collision-time guard
// (Simulation::recheck_collision_times). The char of a cellulose particle at the end of
// conversion (2.3 % of its mass; Di Blasi pattern 4: d = 0.114 mm at 600 kg/m³) against the
// paper's sand (520 µm, 2649 kg/m³), k_n = 1600 N/m, e_n = 0.95, Δt = 1e-6 s: t_c = 1.69 Δt.
#include "support/scene.hpp"

#include "base/error.hpp"
#include "contact/contact_forces.hpp"
#include "contact/contact_lanes.hpp"
#include "simulation/simulation.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

using namespace pyrobed;
using Catch::Matchers::Contains;
using testing::g17;

namespace {

constexpr double pi = std::numbers::pi;
constexpr double d_sand = 520e-6, rho_sand = 2649;
constexpr double d0 = 0.4e-3, rho0 = 600;    // fresh cellulose
const double d_char = std::cbrt(0.023) * d0; // pattern 4, constant density
const double m_sand = rho_sand * pi / 6 * d_sand * d_sand * d_sand;
const double m_char = 0.023 * rho0 * pi / 6 * d0 * d0 * d0;

std::string law(const char* a, const char* b) {
    return std::string("[[contact.pairs]]\nmaterials = [\"") + a + "\", \"" + b +
           "\"]\nstiffness_n_m = 1600.0\nrestitution = 0.95\nfriction = 0.1\n"
           "tangential_stiffness_ratio = 0.2857142857142857\ntangential_damping_ratio = 0.5\n";
}

std::string one(const char* material, double d, const Vec3& c, const Vec3& v) {
    const double a = d; // a box of one lattice site, at its centre
    const auto vec = [](const Vec3& x) {
        return "[" + g17(x.x) + ", " + g17(x.y) + ", " + g17(x.z) + "]";
    };
    return std::string("[[insert]]\nkind = \"lattice\"\nmaterial = \"") + material +
           "\"\ndiameter_m = " + g17(d) + "\nbox_lo_m = " + vec(c - Vec3{a / 2, a / 2, a / 2}) +
           "\nbox_hi_m = " + vec(c + Vec3{a / 2, a / 2, a / 2}) + "\nspacing_m = " + g17(a) +
           "\nvelocity = \"fixed\"\nvelocity_m_s = " + vec(v) + "\n";
}

/// A 10 mm box with a light particle ("light", diameter d_light at density rho_light) at x1
/// and a sand grain at x2, velocities v1, v2; dt = 1e-6 s; `stability` = keys of [stability].
simulation::Case two_body_case(double d_light, double rho_light, const Vec3& x1, const Vec3& v1,
                               const Vec3& x2, const Vec3& v2, const std::string& stability,
                               long steps = 1000) {
    std::string t = "[domain]\nlo_m = [0.0, 0.0, 0.0]\nhi_m = [0.01, 0.01, 0.01]\n"
                    "gravity_m_s2 = [0.0, 0.0, 0.0]\n";
    t += "[[materials]]\nname = \"light\"\ndensity_kg_m3 = " + g17(rho_light) + "\n";
    t += "[[materials]]\nname = \"sand\"\ndensity_kg_m3 = " + g17(rho_sand) + "\n";
    t += "[contact]\n" + law("light", "light") + law("light", "sand") + law("sand", "sand") +
         law("light", "wall") + law("sand", "wall");
    t += one("light", d_light, x1, v1) + one("sand", d_sand, x2, v2);
    t += "[neighbor]\nskin_m = 5e-5\n[time]\ndt_s = 1e-6\nsteps = " + std::to_string(steps) + "\n";
    if (!stability.empty()) t += "[stability]\n" + stability;
    return simulation::parse_case(t, "light.toml", {});
}

// Independent of the engine's helpers: the damped linear oscillator (PHYSICS.md §3.1).
double contact_time(double kn, double e, double meff) {
    const double le = std::log(e);
    const double eta = -2.0 * le * std::sqrt(meff * kn) / std::sqrt(pi * pi + le * le);
    return pi / std::sqrt(kn / meff - eta * eta / (4 * meff * meff));
}

} // namespace

TEST_CASE("char-sand head-on impact with the collision-time limit", "[verification]") {
    // char (pattern 4, rho 600 at d = 0.114 mm) at 0.5 m/s onto a resting sand grain
    const double m_eff = m_char * m_sand / (m_char + m_sand);
    const double tc_law = contact_time(1600, 0.95, m_eff);
    REQUIRE(tc_law / 1e-6 == Approx(1.69).margin(0.01)); // the figure
    const double v = 0.5, gap = 2e-6;
    const Vec3 x2{0.005, 0.005, 0.005};
    const Vec3 x1 = x2 - Vec3{0.5 * (d_char + d_sand) + gap, 0, 0};
    const Vec3 v1{v, 0, 0}, v0{};

    // without the remedy the guard stops the set-up, naming the pair and the remedy
    {
        const auto c = two_body_case(d_char, rho0, x1, v1, x2, v0, "");
        simulation::Simulation sim(c, MPI_COMM_SELF);
        CHECK_THROWS_AS(sim.setup(), InputError);
        simulation::Simulation sim2(c, MPI_COMM_SELF);
        CHECK_THROWS_WITH(sim2.setup(), Contains("light-sand") && Contains("t_c/dt = 1.69") &&
                                            Contains("t_c/dt = 1.19 for light-light") &&
                                            Contains("below pi/2") &&
                                            Contains("stability.min_tc_steps = 10"));
    }
    const auto c = two_body_case(d_char, rho0, x1, v1, x2, v0, "min_tc_steps = 10.0\n");
    simulation::Simulation sim(c, MPI_COMM_SELF);
    sim.setup();
    for (const auto& ct : sim.collision_times()) {
        INFO(ct.pair << ": t_c/dt = " << ct.ratio);
        CHECK(ct.ratio >= 10 * (1 - 1e-12)); // every pair resolved by >= 10 steps
    }
    const auto& p = sim.particles();
    const auto at = [&](std::uint64_t id) {
        for (std::size_t i = 0; i < p.n_owned(); ++i)
            if (p.id[i] == id) return i;
        FAIL("no particle " << id);
        return std::size_t(0);
    };
    const std::size_t ic = at(1), is = at(2);
    REQUIRE(p.material[ic] == 0);
    const double ke0 = 0.5 * p.mass[ic] * v * v;
    double t_start = -1, t_end = -1, max_overlap = 0;
    double g_prev = norm(p.x[ic] - p.x[is]) - 0.5 * (d_char + d_sand);
    for (int k = 0; k < 200 && t_end < 0; ++k) {
        sim.step();
        const double g = norm(p.x[at(1)] - p.x[at(2)]) - 0.5 * (d_char + d_sand);
        const double t = sim.time();
        if (t_start < 0 && g_prev > 0 && g <= 0) t_start = t - 1e-6 * g / (g - g_prev);
        if (t_start >= 0 && g_prev <= 0 && g > 0) t_end = t - 1e-6 * g / (g - g_prev);
        max_overlap = std::max(max_overlap, -g);
        g_prev = g;
    }
    REQUIRE(t_start >= 0);
    REQUIRE(t_end > t_start);
    for (int k = 0; k < 3; ++k) sim.step();
    const auto& q = sim.particles();
    const Vec3 vc = q.v[at(1)], vs = q.v[at(2)];
    const double e = (vs.x - vc.x) / v;
    const double ke1 = 0.5 * q.mass[at(1)] * dot(vc, vc) + 0.5 * q.mass[at(2)] * dot(vs, vs);
    // Tolerances. At t_c = 10 dt the velocity Verlet error of e_n (first order in dt / t_c,
    // through the dashpot's half-step velocity, plus the phase of the first touch between two
    // steps) is at most 1.29 % over 32 phases and 0.1-1 m/s (bench/char_contact), the worst at
    // a first touch on a step, as here (this run: e = 0.9623, the harness's figure); 2 % leaves
    // a margin of 1.5 and still fails the status quo by far (e up to 2.5 there, energy x 6.4).
    CHECK(e == Approx(0.95).epsilon(0.02));
    // The limited law has t_c = 10 dt exactly (its e_n unchanged); the measured contact time
    // (gap interpolated between steps) is within 0.7 % of it (bench/char_contact): 3 %.
    CHECK(t_end - t_start == Approx(10e-6).epsilon(0.03));
    // No energy gained: the CM-frame energy after is e² of the one before, and the lab-frame
    // energy after is below the one before (the dashpot dissipates).
    CHECK(ke1 < ke0);
    // Overlap: below v / ω_d = v t_c / π = 1.59 µm for the softened spring (0.5 m/s, 10 µs;
    // measured 1.57 µm: the dashpot takes little before the peak), 10 % for the sampling of
    // the steps; well under stability.overlap_warn of the char's diameter (5.7 µm)
    CHECK(max_overlap < 1.1 * v * 10e-6 / pi);
    CHECK(max_overlap < 0.05 * d_char);
}

TEST_CASE("char-wall impact with the collision-time limit", "[verification]") {
    // the wall loop's softened law: char (pattern 4) at 0.5 m/s onto the wall x = 0, the sand
    // grain far away; t_c = 10 dt, e_n within the 2 % of the pair test (the same law and
    // integrator with m_eff = m instead of 0.998 m)
    const double v = 0.5;
    const Vec3 x1{0.5 * d_char + 2.3e-6, 0.005, 0.005}, x2{0.008, 0.005, 0.005};
    const auto c = two_body_case(d_char, rho0, x1, {-v, 0, 0}, x2, {}, "min_tc_steps = 10.0\n");
    simulation::Simulation sim(c, MPI_COMM_SELF);
    sim.setup();
    const auto& p = sim.particles();
    const std::size_t i = p.material[0] == 0 ? 0 : 1;
    double t_start = -1, t_end = -1, g_prev = p.x[i].x - 0.5 * d_char;
    for (int k = 0; k < 200 && t_end < 0; ++k) {
        sim.step();
        const double g = sim.particles().x[i].x - 0.5 * d_char, t = sim.time();
        if (t_start < 0 && g_prev > 0 && g <= 0) t_start = t - 1e-6 * g / (g - g_prev);
        if (t_start >= 0 && g_prev <= 0 && g > 0) t_end = t - 1e-6 * g / (g - g_prev);
        g_prev = g;
    }
    REQUIRE(t_end > t_start);
    REQUIRE(t_start > 0);
    for (int k = 0; k < 3; ++k) sim.step();
    const double e = sim.particles().v[i].x / v;
    INFO("e = " << e << ", contact time " << t_end - t_start << " s");
    CHECK(e == Approx(0.95).epsilon(0.02));
    CHECK(t_end - t_start == Approx(10e-6).epsilon(0.03));
}

TEST_CASE("softened contacts in a one-material scene (the uniform pair loop)", "[verification]") {
    // two equal grains (1 mm, 2500 kg/m³, k_n = 1600 N/m, e_n = 0.95) at dt = t_c/3, softened
    // to t_c = 10 dt: the loop for identical particles takes its constant law through
    // pair_law(); e_n and t_c within the tolerances of the char-sand test (same t_c/dt)
    const double d = 1e-3, m = 2500 * pi / 6 * d * d * d;
    const double tc = contact_time(1600, 0.95, m / 2), dt = tc / 3, v = 0.1;
    testing::Scene s;
    s.dt = dt;
    s.steps = 400;
    s.skin = 1e-4;
    s.extra = "[stability]\nmin_tc_steps = 10.0\n";
    const double c1[3] = {0.0045, 0.005, 0.005}, c2[3] = {0.0045 + d + 0.5 * v * dt, 0.005, 0.005};
    const double v1[3] = {v, 0, 0}, v2[3] = {-v, 0, 0};
    s.inserts = testing::one_particle(c1, d, v1) + testing::one_particle(c2, d, v2);
    simulation::Simulation sim(testing::make_case(s), MPI_COMM_SELF);
    sim.setup();
    const auto& p = sim.particles();
    double t_start = -1, t_end = -1, g_prev = norm(p.x[0] - p.x[1]) - d;
    for (int k = 0; k < 200 && t_end < 0; ++k) {
        sim.step();
        const double g = norm(sim.particles().x[0] - sim.particles().x[1]) - d, t = sim.time();
        if (t_start < 0 && g_prev > 0 && g <= 0) t_start = t - dt * g / (g - g_prev);
        if (t_start >= 0 && g_prev <= 0 && g > 0) t_end = t - dt * g / (g - g_prev);
        g_prev = g;
    }
    REQUIRE(t_end > t_start);
    REQUIRE(t_start > 0);
    for (int k = 0; k < 3; ++k) sim.step();
    const auto& q = sim.particles();
    const double e = std::abs(q.v[1].x - q.v[0].x) / (2 * v);
    INFO("e = " << e << ", contact time " << (t_end - t_start) / dt << " dt");
    CHECK(e == Approx(0.95).epsilon(0.02));
    CHECK(t_end - t_start == Approx(10 * dt).epsilon(0.03));
}

TEST_CASE("the collision-time limit leaves unaffected scenes bitwise unchanged", "[unit]") {
    // sand against fresh cellulose: t_c = 10.6 dt, above min_tc_steps = 10; and a sand-only
    // cluster moving through many steps and wall hits: bitwise the same with and without it
    const Vec3 x2{0.005, 0.005, 0.005};
    const Vec3 x1 = x2 - Vec3{0.5 * (d0 + d_sand) + 1e-6, 0, 0};
    const Vec3 v1{0.7, 0.1, 0}, v2{-0.3, 0, 0.2};
    std::vector<Vec3> runs[2];
    for (int limited = 0; limited < 2; ++limited) {
        const auto c =
            two_body_case(d0, rho0, x1, v1, x2, v2, limited ? "min_tc_steps = 10.0\n" : "", 3000);
        simulation::Simulation sim(c, MPI_COMM_SELF);
        sim.setup();
        sim.run(3000);
        const auto& p = sim.particles();
        for (std::size_t i = 0; i < p.n_owned(); ++i)
            runs[limited].push_back(p.x[i]), runs[limited].push_back(p.v[i]),
                runs[limited].push_back(p.omega[i]);
    }
    REQUIRE(runs[0].size() == 6);
    CHECK(norm(runs[0][1] - Vec3{0.7, 0.1, 0}) > 0.01); // they collided
    for (std::size_t k = 0; k < runs[0].size(); ++k) {
        CHECK(runs[0][k].x == runs[1][k].x);
        CHECK(runs[0][k].y == runs[1][k].y);
        CHECK(runs[0][k].z == runs[1][k].z);
    }
}

TEST_CASE("pair loop with softened light pairs equals the scalar law pair by pair", "[unit]") {
    // a random cluster of sand and char (the lanes mix softened and unsoftened pairs) against
    // spring_dashpot() with pair_law() per pair: the same operations, so agreement to round-off
    // of the summation order only
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    particles::ParticleStore p;
    const double side = 2.5e-3;
    for (int i = 0; i < 300; ++i) {
        const bool light = i % 3 == 0;
        const double r = light ? d_char / 2 : d_sand / 2;
        const Vec3 x{side * u(rng), side * u(rng), side * u(rng)};
        p.add(static_cast<std::uint64_t>(i + 1), light ? 1 : 0, r, light ? m_char : m_sand, x,
              {u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5},
              {300 * (u(rng) - 0.5), 300 * (u(rng) - 0.5), 300 * (u(rng) - 0.5)});
    }
    p.set_owned(p.n_local());
    particles::NeighborList list;
    list.build(p, 2e-5, {0, 0, 0}, {side, side, side}, d_sand + 2e-5);
    std::vector<contact::PairLaw> laws;
    for (const char* a : {"sand", "char"})
        for (const char* b : {"sand", "char"})
            laws.push_back({a, b, 1600, 0.95, 0.1, 2.0 / 7.0, 0.5, ""});
    const double dt = 1e-6;
    const auto model = contact::ContactModel::build({"sand", "char"}, laws, 10 * dt);
    contact::PairHistory shear;
    shear.xi.assign(list.n_pairs(), Vec3{});
    shear.touching.assign(list.n_pairs(), 0);
    for (std::size_t k = 0; k < list.n_pairs(); ++k)
        shear.xi[k] = 1e-6 * Vec3{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5}, shear.touching[k] = 1;
    auto ref_shear = shear;
    contact::ContactStats stats;
    contact::add_pair_forces(p, list, model, shear, dt, stats, false);

    std::vector<Vec3> f(p.n_local()), t(p.n_local());
    int softened = 0, stiff = 0;
    for (std::size_t i = 0; i < p.n_local(); ++i)
        for (std::int32_t k = list.first[i]; k < list.first[i + 1]; ++k) {
            const auto j = static_cast<std::size_t>(list.nbr[static_cast<std::size_t>(k)]);
            const Vec3 d = p.x[i] - p.x[j];
            const double rsum = p.radius[i] + p.radius[j], dist = norm(d);
            if (dist >= rsum) { // a pair that stopped touching forgets its spring
                ref_shear.xi[static_cast<std::size_t>(k)] = Vec3{};
                continue;
            }
            const double meff = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
            const auto& law0 = model.law(p.material[i], p.material[j]);
            const auto c = contact::pair_law(law0, meff, std::sqrt(meff));
            (c.kn < law0.kn ? softened : stiff) += 1;
            const auto res = contact::spring_dashpot(
                c, d, dist, rsum - dist, p.v[i] - p.v[j],
                p.radius[i] * p.omega[i] + p.radius[j] * p.omega[j], std::sqrt(meff), dt,
                ref_shear.xi[static_cast<std::size_t>(k)]);
            f[i] += res.force, f[j] -= res.force;
            t[i] -= p.radius[i] * res.n_cross_ft, t[j] -= p.radius[j] * res.n_cross_ft;
        }
    REQUIRE(softened > 20); // light pairs present, softened by 1600 -> ~45 N/m
    REQUIRE(stiff > 20);    // sand-sand pairs, unsoftened
    std::vector<Vec3> pf(p.force.begin(), p.force.end()), pt(p.torque.begin(), p.torque.end());
    // the scalar and the lane law agree to the last bits per pair; sums over ~6 contacts per
    // particle in another order differ by a few ulps of the largest force: 1e-12 relative
    CHECK(testing::max_rel(pf, f) < 1e-12);
    CHECK(testing::max_rel(pt, t) < 1e-12);
    double dxi = 0;
    for (std::size_t k = 0; k < list.n_pairs(); ++k)
        dxi = std::max(dxi, norm(shear.xi[k] - ref_shear.xi[k]));
    CHECK(dxi < 1e-18); // xi ~ 1e-6 m: bitwise or nearly
}

TEST_CASE("guard: a particle that becomes too light during the run stops it", "[unit]") {
    // fresh cellulose (t_c = 10.6 dt against sand, accepted) loses 97.7 % of its mass between
    // two steps, as at the end of its conversion (here by hand): the next list build stops the
    // run with a NumericalError naming the pair, the masses, the step and the remedy, before
    // the step's forces; with stability.min_tc_steps = 10 the run goes on, resolved
    const Vec3 x1{0.003, 0.005, 0.005}, x2{0.007, 0.005, 0.005};
    const Vec3 v1{1.0, 0, 0}, v2{-1.0, 0, 0}; // a list build within ~25 steps (skin 50 µm)
    for (const bool remedy : {false, true}) {
        const auto c =
            two_body_case(d0, rho0, x1, v1, x2, v2, remedy ? "min_tc_steps = 10.0\n" : "");
        simulation::Simulation sim(c, MPI_COMM_SELF);
        sim.setup();
        for (int k = 0; k < 5; ++k) sim.step();
        auto& p = sim.particles();
        const std::size_t i = p.material[0] == 0 ? 0 : 1;
        p.mass[i] *= 0.023; // the char of pattern 1: same size, 2.3 % of the mass
        p.derive(i, i + 1);
        const auto rebuilds = sim.rebuilds();
        if (!remedy) {
            CHECK_THROWS_AS(sim.recheck_collision_times(), NumericalError);
            CHECK_THROWS_WITH(sim.recheck_collision_times(),
                              Contains("unresolved contacts at step 5") &&
                                  Contains("t_c/dt = 1.19 for light-light") &&
                                  Contains("t_c/dt = 1.69 for light-sand") &&
                                  Contains("smallest masses 4.624e-10 kg and 1.95e-07 kg") &&
                                  Contains("stability.min_tc_steps = 10"));
            // and within the run, at its next list build
            long steps = 0;
            bool thrown = false;
            try {
                for (; steps < 100; ++steps) sim.step();
            } catch (const NumericalError& e) {
                thrown = true;
                CHECK_THAT(e.what(), Contains("light-sand") && Contains("before the forces"));
            }
            CHECK(thrown);
            CHECK(steps < 40);
            CHECK(sim.rebuilds() == rebuilds + 1);
            const auto& q = sim.particles();
            for (std::size_t k = 0; k < q.n_owned(); ++k)
                CHECK(std::isfinite(norm(q.x[k]) + norm(q.v[k])));
        } else {
            CHECK_NOTHROW(sim.recheck_collision_times());
            CHECK_NOTHROW(sim.run(100));
            CHECK(sim.rebuilds() > rebuilds);
            for (const auto& ct : sim.collision_times())
                if (ct.pair == "light-sand") {
                    CHECK(ct.limited());
                    CHECK(ct.ratio == Approx(10).epsilon(1e-12));
                    CHECK(ct.tc_law_s / 1e-6 == Approx(1.69).margin(0.01));
                }
        }
    }
}

TEST_CASE("stability.min_tc_steps: 0 or at least 2", "[unit]") {
    const Vec3 x1{0.003, 0.005, 0.005}, x2{0.007, 0.005, 0.005};
    CHECK_NOTHROW(two_body_case(d0, rho0, x1, {}, x2, {}, "min_tc_steps = 0.0\n"));
    CHECK_NOTHROW(two_body_case(d0, rho0, x1, {}, x2, {}, "min_tc_steps = 2.0\n"));
    CHECK_THROWS_WITH(two_body_case(d0, rho0, x1, {}, x2, {}, "min_tc_steps = 1.5\n"),
                      Contains("stability.min_tc_steps = 1.5") && Contains("at least 2"));
    CHECK_THROWS_WITH(two_body_case(d0, rho0, x1, {}, x2, {}, "min_tc_steps = -1.0\n"),
                      Contains("min_tc_steps"));
}
