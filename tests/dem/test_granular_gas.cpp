// Verification of many-particle behaviour: energy conservation of an elastic gas in a closed box,
// Haff's cooling law in a periodic box, and the packing fraction of a poured bed.
#include "support/scene.hpp"

#include "simulation/simulation.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace pyrobed;
using pyrobed::testing::Scene;

namespace {

constexpr double pi = std::numbers::pi;

std::string random_insert(double d, const double lo[3], const double hi[3], long count,
                          double sigma, std::uint64_t seed = 3) {
    std::string t = "[[insert]]\nkind = \"random\"\nmaterial = \"grain\"\ndiameter_m = ";
    t += testing::g17(d);
    t += "\nbox_lo_m = " + testing::vec(lo);
    t += "\nbox_hi_m = " + testing::vec(hi);
    t += "\ncount = " + std::to_string(count);
    t += "\nseed = " + std::to_string(seed);
    t += "\nvelocity = \"gaussian\"\nvelocity_sigma_m_s = " + testing::g17(sigma) + "\n";
    return t;
}

// Kinetic (translational + rotational) plus elastic spring energy of pairs and walls (1 rank).
double total_energy(const particles::ParticleStore& p, double kn, const Scene& s) {
    double e = 0;
    const std::size_t n = p.n_owned();
    for (std::size_t i = 0; i < n; ++i) {
        e += 0.5 * p.mass[i] * dot(p.v[i], p.v[i]) +
             0.5 / p.inv_inertia[i] * dot(p.omega[i], p.omega[i]);
        for (std::size_t j = i + 1; j < n; ++j) {
            const double ov = p.radius[i] + p.radius[j] - norm(p.x[i] - p.x[j]);
            if (ov > 0) e += 0.5 * kn * ov * ov;
        }
        for (int d = 0; d < 3; ++d) {
            const double lo = p.radius[i] - (p.x[i][d] - s.lo[d]);
            const double hi = p.radius[i] - (s.hi[d] - p.x[i][d]);
            if (lo > 0) e += 0.5 * kn * lo * lo;
            if (hi > 0) e += 0.5 * kn * hi * hi;
        }
    }
    return e;
}

} // namespace

TEST_CASE("elastic particles in a closed box conserve energy", "[verification]") {
    // e_n = 1, μ = 0: no dissipation; velocity Verlet is symplectic, so the energy error
    // oscillates with contacts but does not drift. Drift = change of the mean energy between the
    // first and last 2 % of 1e5 steps; required < 1e-4 relative (issue target).
    Scene s;
    const double d = 1e-3;
    s.hi[0] = s.hi[1] = s.hi[2] = 0.008;
    s.pair = {1600, 1.0, 0.0, 2.0 / 7.0, 0.5};
    s.wall = s.pair;
    const double m = 2500 * pi / 6 * d * d * d;
    s.dt = pi * std::sqrt(0.5 * m / 1600) / 50;
    s.steps = 100000;
    const double lo[3] = {0.0006, 0.0006, 0.0006}, hi[3] = {0.0074, 0.0074, 0.0074};
    s.inserts = random_insert(d, lo, hi, 100, 0.1);
    const auto c = testing::make_case(s);
    simulation::Simulation sim(c, MPI_COMM_SELF);
    sim.setup();
    const long window = 2000;
    double e_first = 0, e_last = 0;
    for (long k = 0; k < s.steps; ++k) {
        sim.step();
        if (k < window) e_first += total_energy(sim.particles(), 1600, s) / window;
        if (k >= s.steps - window) e_last += total_energy(sim.particles(), 1600, s) / window;
    }
    const double drift = std::abs(e_last - e_first) / e_first;
    WARN("elastic box: relative energy drift over 1e5 steps " << drift << ", rebuilds "
                                                              << sim.rebuilds());
    CHECK(drift < 1e-4);
    CHECK(sim.rebuilds() > 10); // the gas really moved through many list rebuilds
}

TEST_CASE("Haff's law: homogeneous cooling of a granular gas", "[verification]") {
    // Smooth (μ = 0) inelastic spheres, e_n = 0.9, solid fraction φ = 0.05, periodic box.
    // T(t) = T0 / (1 + t/τ)², with T = <v_x²> (per component) and, from the Enskog collision
    // frequency ω_c = 4 √π n d² g0 √T and the mean energy loss per collision (1 - e²) m T:
    //   τ = 3 / (2 √π (1 - e²) n d² g0 √T0),  g0 = (1 - φ/2) / (1 - φ)³ (Carnahan-Starling).
    // Tolerance 10 % (issue): finite contact duration, the small soft-sphere overlap and
    // statistical noise of 1000 particles over t <= 2τ (T falls ninefold) stay well inside it.
    const double d = 1e-3, phi = 0.05, e = 0.9, sigma = 1.0;
    const long n_particles = 1000;
    const double vol_p = pi / 6 * d * d * d;
    const double L = std::cbrt(n_particles * vol_p / phi);
    Scene s;
    s.hi[0] = s.hi[1] = s.hi[2] = L;
    s.periodic[0] = s.periodic[1] = s.periodic[2] = true;
    s.pair = {4000, e, 0.0, 2.0 / 7.0, 0.5};
    const double m = 2500 * vol_p;
    s.dt = pi * std::sqrt(0.5 * m / 4000) / 50;
    // centres kept d/2 from the periodic faces (kept from before insertion saw periodic images)
    const double lo[3] = {d / 2, d / 2, d / 2}, hi[3] = {L - d / 2, L - d / 2, L - d / 2};
    s.inserts = random_insert(d, lo, hi, n_particles, sigma, 11);
    const double n = n_particles / (L * L * L);
    const double g0 = (1 - phi / 2) / std::pow(1 - phi, 3);
    const double tau = 3.0 / (2 * std::sqrt(pi) * (1 - e * e) * n * d * d * g0 * sigma);
    s.steps = static_cast<long>(2 * tau / s.dt);
    const auto c = testing::make_case(s);
    simulation::Simulation sim(c, MPI_COMM_SELF);
    sim.setup();
    auto temperature = [&] {
        const auto& p = sim.particles();
        double t = 0;
        for (std::size_t i = 0; i < p.n_owned(); ++i) t += dot(p.v[i], p.v[i]) / 3;
        return t / static_cast<double>(p.n_owned());
    };
    const double T0 = temperature();
    double worst = 0;
    for (int k = 1; k <= 8; ++k) {
        while (sim.time() < k * tau / 4) sim.step();
        const double haff = T0 / std::pow(1 + sim.time() / tau, 2);
        const double rel = temperature() / haff - 1;
        worst = std::max(worst, std::abs(rel));
        WARN("t/tau = " << sim.time() / tau << ": T/T0 = " << temperature() / T0 << ", Haff "
                        << haff / T0 << ", deviation " << rel);
    }
    CHECK(worst < 0.10);
}

TEST_CASE("poured monodisperse bed settles to random packing", "[verification]") {
    // 1800 spheres of the paper's size poured from a loose lattice into a box periodic in x and
    // y (no side walls to loosen the packing). Packing fraction in the bed core (3 d above the
    // floor to 3 d below the surface); random packing of frictional spheres: [0.58, 0.64].
    const double d = 520e-6;
    Scene s;
    s.hi[0] = s.hi[1] = 12 * d;
    s.hi[2] = 60 * d;
    s.periodic[0] = s.periodic[1] = true;
    s.g[2] = -9.81;
    s.density = 2649;
    s.pair = {1600, 0.5, 0.1, 2.0 / 7.0, 0.5};
    s.wall = s.pair;
    s.dt = 1e-6;
    s.steps = 120000;
    const double lo[3] = {0, 0, 2 * d}, hi[3] = {12 * d, 12 * d, 58 * d};
    s.inserts = "[[insert]]\nkind = \"lattice\"\nmaterial = \"grain\"\ndiameter_m = ";
    s.inserts += testing::g17(d);
    s.inserts += "\nbox_lo_m = " + testing::vec(lo);
    s.inserts += "\nbox_hi_m = " + testing::vec(hi);
    s.inserts += "\nspacing_m = " + testing::g17(1.2 * d);
    s.inserts += "\nvelocity = \"gaussian\"\nvelocity_sigma_m_s = 0.05\n";
    s.extra = "[stability]\ntc_ratio_warn = 10.0\n";
    const auto c = testing::make_case(s);
    simulation::Simulation sim(c, MPI_COMM_SELF);
    sim.setup();
    sim.run(s.steps);
    const auto& p = sim.particles();
    std::vector<double> z;
    for (std::size_t i = 0; i < p.n_owned(); ++i) z.push_back(p.x[i].z);
    std::sort(z.begin(), z.end());
    const double top = z[static_cast<std::size_t>(0.97 * static_cast<double>(z.size()))];
    const double z1 = 3 * d, z2 = top - 3 * d;
    REQUIRE(z2 > z1 + 5 * d);
    double vol = 0;
    for (double zi : z)
        if (zi >= z1 && zi < z2) vol += pi / 6 * d * d * d;
    const double packing = vol / (s.hi[0] * s.hi[1] * (z2 - z1));
    const auto t = sim.thermo();
    WARN("poured bed: packing fraction " << packing << " in z = [" << z1 << ", " << z2
                                         << "] m, kinetic energy " << t.kinetic_energy << " J");
    CHECK(t.kinetic_energy < 1e-9); // settled
    CHECK(packing >= 0.58);
    CHECK(packing <= 0.64);
}
