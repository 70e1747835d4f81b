// Particle heat transfer through the engine (engine/thermal, coupling/convection): the
// conduction of two touching spheres and the lumped heat-up of one particle against their
// analytic solutions (PHYSICS.md §5), and a mixing bed of hot and cold grains that conserves
// its enthalpy to round-off and gives the same temperatures on 1-4 ranks.
#include "support/scene.hpp"

#include "base/mpi_env.hpp"
#include "particles/neighbor_list.hpp"
#include "simulation/simulation.hpp"
#include "thermal/conduction.hpp"
#include "thermal/heat_laws.hpp"
#include "thermal/temperature.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace pyrobed;

namespace {

using testing::g17;
using testing::world_rank;
using testing::world_size;

constexpr double pi = std::numbers::pi;

/// Sand of the paper (2649 kg/m³, c_p 800, k 1.0, E 5 GPa, ν 0.3).
std::string sand_thermal() {
    return "heat_capacity_j_kg_k = 800.0\nconductivity_w_m_k = 1.0\n"
           "youngs_modulus_pa = 5e9\npoisson_ratio = 0.3\n";
}

/// Two spheres of radius r whose centres are l apart, at rest, T1 and T2; no gas, no walls.
struct TwoSpheres {
    particles::ParticleStore p;
    thermal::ParticleFields f = thermal::ParticleFields::declare(p);
    particles::NeighborList list;
    TwoSpheres(double r, double l, double m, double t1, double t2) {
        p.add(1, 0, r, m, {0, 0, 0}, {});
        p.add(2, 0, r, m, {l, 0, 0}, {});
        p[f.temperature] = {t1, t2};
        list.build(p, 1e-5, {-3 * r, -3 * r, -3 * r}, {l + 3 * r, 3 * r, 3 * r}, 4 * r);
    }
};

} // namespace

TEST_CASE("two touching spheres in vacuum: the temperature difference decays at the analytic "
          "rate",
          "[verification]") {
    // PHYSICS.md §5: ΔT(t) = ΔT_0 exp(−H (1/(m1 c1) + 1/(m2 c2)) t), H = 4 k1 k2/(k1 + k2) R_c.
    // Sand of 520 µm pressed by the paper's spring (k_n = 1600 N/m) with 2 mN (an overlap of
    // 1.25 µm). The explicit heat step changes the decay per step from exp(−λ dt) to 1 − λ dt:
    // with λ dt = 1e-3 the rate is off by λ dt / 2 = 5e-4 relative, below the 1 % bound; the
    // bound holds the conduction law and the step together (a factor 2 in R_c or H fails it).
    const double r = 260e-6, rho = 2649, c = 800, k = 1.0, kn = 1600;
    const double m = rho * 4.0 / 3.0 * pi * r * r * r;
    const double delta = 2e-3 / kn, l = 2 * r - delta;
    for (const auto model : {thermal::ContactConduction::batchelor_obrien,
                             thermal::ContactConduction::batchelor_obrien_corrected}) {
        thermal::HeatParams heat;
        heat.enabled = true;
        heat.contact = model;
        heat.materials = {{c, k, 5e9, 0.3}};
        const auto cm = thermal::make_conduction_model(heat, {kn}, {kn}, 0.0);
        // the analytic H, from the geometry written out here (not the engine's kernels)
        double overlap = delta;
        if (model == thermal::ContactConduction::batchelor_obrien_corrected) {
            const double e_star = 5e9 / (2 * (1 - 0.09)); // E1 E2 / (E1(1−ν2²) + E2(1−ν1²))
            const double kh = 4.0 / 3.0 * e_star * std::sqrt(r / 2);
            overlap = std::pow(kn * delta / kh, 2.0 / 3.0);
        }
        const double lc = 2 * r - overlap, rc = std::sqrt(r * r - lc * lc / 4);
        const double H = 4 * k * k / (2 * k) * rc;
        const double lambda = H * 2 / (m * c);
        const double dt = 1e-3 / lambda;
        TwoSpheres s(r, l, m, 800.0, 300.0);
        std::vector<double> inv_c{1.0 / c}, g;
        const int steps = 2000; // to exp(−2) of ΔT_0
        for (int n = 0; n < steps; ++n) {
            g.assign(2, 0.0);
            const auto st = thermal::conduct(s.p, s.list, s.f, cm, {}, g);
            CHECK(st.contact_pairs == 1);
            thermal::advance_temperature(s.p, s.p[s.f.temperature], {&s.p[s.f.heat_contact]}, inv_c,
                                         g, dt);
        }
        const auto& T = s.p[s.f.temperature];
        const double rate = -std::log((T[1] - T[0]) / (300.0 - 800.0)) / (steps * dt);
        WARN((model == thermal::ContactConduction::batchelor_obrien ? "spring overlap"
                                                                    : "corrected overlap")
             << ": H = " << H << " W/K (R_c = " << rc << " m), decay rate " << rate
             << " 1/s, analytic " << lambda);
        CHECK(std::abs(rate / lambda - 1) < 0.01);
        // heat is exchanged, not made: the mean temperature stays put (round-off)
        CHECK(std::abs(T[0] + T[1] - 1100.0) < 1e-10);
    }
}

TEST_CASE("softened light contacts conduct through the radius of their own spring's force",
          "[verification]") {
    // stability.min_tc_steps softens a light pair's spring to k = K m_eff
    // (docs/light-particles.md); the corrected contact radius (PHYSICS.md §3.4, eq. 34-35) must
    // use the force of that spring, K m_eff δ, not the law's k_n δ. Two char grains of pattern 4
    // (d = 114 µm, 600 kg/m³) pressed 0.5 µm: the conductance against the radius written out
    // here with the softened spring (round-off), and against the law's spring it must differ.
    const double r = 57e-6, rho = 600, k = 0.07, kn = 1600, delta = 0.5e-6;
    const double m = rho * 4.0 / 3.0 * pi * r * r * r, m_eff = m / 2;
    const double K = 2.0e9; // 1/s²: a limit with K m_eff well below k_n
    REQUIRE(K * m_eff < 0.1 * kn);
    thermal::HeatParams heat;
    heat.enabled = true;
    heat.contact = thermal::ContactConduction::batchelor_obrien_corrected;
    heat.materials = {{1100, k, 20e6, 0.3}};
    auto cm = thermal::make_conduction_model(heat, {kn}, {kn}, 0.0);
    const auto conductance = [&](const thermal::ConductionModel& model) {
        TwoSpheres s(r, 2 * r - delta, m, 800.0, 700.0);
        std::vector<double> g(2, 0.0);
        REQUIRE(thermal::conduct(s.p, s.list, s.f, model, {}, g).contact_pairs == 1);
        return s.p[s.f.heat_contact][0] / (700.0 - 800.0);
    };
    const auto written_out = [&](double spring) {
        const double e_star = 20e6 / (2 * (1 - 0.09));
        const double kh = 4.0 / 3.0 * e_star * std::sqrt(r / 2);
        const double overlap = std::pow(spring * delta / kh, 2.0 / 3.0);
        const double lc = 2 * r - overlap;
        return 4 * k * k / (2 * k) * std::sqrt(r * r - lc * lc / 4);
    };
    const double h_law = conductance(cm);
    CHECK(h_law == Approx(written_out(kn)).epsilon(1e-12));
    cm.mass_limit = {2 * m_eff};
    cm.stiffness_per_mass = {K};
    cm.wall_mass_limit = {2 * m};
    cm.wall_stiffness_per_mass = {K};
    const double h_soft = conductance(cm);
    CHECK(h_soft == Approx(written_out(K * m_eff)).epsilon(1e-12));
    CHECK(h_soft < 0.5 * h_law); // the softer spring's force is smaller: a smaller contact
}

namespace {

/// One particle at rest in the middle of a closed box of gas at rest (no gravity): an
/// isothermal gas at 773 K is a bath of infinite heat capacity.
testing::Scene heat_up_scene(double d, long steps) {
    testing::Scene s;
    const double L = 0.008;
    for (int a = 0; a < 3; ++a) s.hi[a] = L;
    s.density = 2649;
    s.pair = {1600, 0.9, 0.1, 2.0 / 7.0, 0.5};
    s.wall = s.pair;
    s.dt = 1e-4; // the particle never touches anything: no contact limits the step
    s.steps = steps;
    s.material = sand_thermal();
    const double c[3] = {L / 2 + 1e-4, L / 2 + 2e-4, L / 2 - 1e-4}, v[3] = {0, 0, 0};
    s.inserts = testing::one_particle(c, d, v) + "temperature_k = 300.0\n";
    s.extra = "[stability]\nallow_low_tc_ratio = true\n"
              "[gas]\nmodel = \"isothermal\"\ncells = [4, 4, 4]\ndt_s = 1e-4\n"
              "viscosity_pa_s = 3.58e-5\nmolar_mass_kg_kmol = 28.013\ntemperature_k = 773.0\n"
              "pressure_pa = 101325.0\ndrag = \"gidaspow\"\n"
              "heat_capacity_j_kg_k = 1121.0\nconductivity_w_m_k = 0.0565\n"
              "x_lo = \"no_slip\"\nx_hi = \"no_slip\"\ny_lo = \"no_slip\"\ny_hi = \"no_slip\"\n"
              "z_lo = \"no_slip\"\nz_hi = \"no_slip\"\n"
              "[heat]\nmodel = \"particles\"\nconvection = true\ncontact_conduction = \"none\"\n"
              "pfp_conduction = \"none\"\nevery_steps = 1\nwalls = \"adiabatic\"\n";
    return s;
}

} // namespace

TEST_CASE("lumped heat-up of one particle in a hot gas bath follows the exponential",
          "[verification]") {
    // PHYSICS.md §5: T_p = T_f − (T_f − T_0) exp(−t/τ), τ = ρ c d / (6 h), h = Nu k_f / d; at
    // rest Re = 0 and Gunn gives Nu = 7 − 10 ε + 5 ε², ε the gas fraction at the particle
    // (1 − V_p / V_cell spread by DPVM: read from the engine's sample). The heat step is the
    // fluid step (1e-4 s) against τ ≈ 0.85 s: explicit Euler's rate is off by Δt/(2τ) = 6e-5
    // relative. The 0.5 % of ΔT bound (the issue's) covers that and the slip the pressure
    // noise gives a resting particle; a wrong Nu, area or c_p (factors) fails it.
    const double d = 520e-6;
    const double kf = 0.0565, rho = 2649, c = 800;
    const long steps = 25500; // 3 τ (checked below)
    const auto cs = testing::make_case(heat_up_scene(d, steps));
    simulation::Simulation sim(cs, MPI_COMM_WORLD);
    sim.setup();
    const auto& p = sim.particles();
    const auto tf = thermal::ParticleFields::of(p);
    const auto cf = coupling::ParticleFields::of(p);
    double eps = p.n_owned() ? p[cf.gas_volume_fraction][0] : 0.0;
    MPI_Allreduce(MPI_IN_PLACE, &eps, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    REQUIRE(eps > 0.95);
    const double nu = 7 - 10 * eps + 5 * eps * eps;
    const double h = nu * kf / d, tau = rho * c * d / (6 * h);
    REQUIRE(steps * cs.time.dt_s > 2.9 * tau);
    double worst = 0;
    int checked = 0;
    for (long n = 1; n <= steps; ++n) {
        sim.step();
        if (n % 500 != 0) continue;
        double T = p.n_owned() ? p[tf.temperature][0] : 0.0;
        MPI_Allreduce(MPI_IN_PLACE, &T, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
        const double t = sim.time();
        const double exact = 773 - (773 - 300) * std::exp(-t / tau);
        worst = std::max(worst, std::abs(T - exact) / (773 - 300));
        ++checked;
    }
    WARN("lumped heat-up: tau = " << tau << " s, worst |T - exact| / dT = " << worst << " over "
                                  << checked << " samples up to " << sim.time() << " s");
    CHECK(checked == 51);
    CHECK(worst < 0.005);
}

namespace {

/// testing::mixing_scene with hot grains (900 K) at x < 6 mm and cold ones (300 K) beside them,
/// the two lattices 10 µm apart: contact conduction (corrected) as they mix and, with fixed
/// walls, from the walls at 500 K.
testing::Scene hot_cold_mixing(long steps, bool fixed_walls) {
    testing::Scene s = testing::mixing_scene(steps);
    // a grain that conducts fast (c_p 10 J/kg/K, k 100 W/m/K: τ = m c / H ≈ 3 ms, against 23 s
    // for sand), so that a few hundred steps of 0.5 µs move tens of kelvin
    s.material = "heat_capacity_j_kg_k = 10.0\nconductivity_w_m_k = 100.0\n"
                 "youngs_modulus_pa = 5e9\npoisson_ratio = 0.3\n";
    const double lo[3] = {0.0, 0.0, 0.0}, mid[3] = {0.006, 0.0055, 0.009},
                 mid2[3] = {0.00606, 0.0, 0.0}, hi[3] = {0.0115, 0.0055, 0.009};
    const auto region = [](const double* a, const double* b, double t) {
        return "[[insert]]\nkind = \"lattice\"\nmaterial = \"grain\"\ndiameter_m = 0.001\n"
               "box_lo_m = " +
               testing::vec(a) + "\nbox_hi_m = " + testing::vec(b) +
               "\nspacing_m = 0.00101\nvelocity = \"gaussian\"\nvelocity_sigma_m_s = 0.5\n"
               "temperature_k = " +
               g17(t) + "\n";
    };
    s.inserts = region(lo, mid, 900.0) + region(mid2, hi, 300.0);
    s.extra += "[heat]\nmodel = \"particles\"\nconvection = false\n"
               "contact_conduction = \"batchelor_obrien_corrected\"\npfp_conduction = \"none\"\n"
               "every_steps = 2\n";
    s.extra += fixed_walls ? "walls = \"fixed\"\nwall_temperature_k = 500.0\n"
                             "wall_conductivity_w_m_k = 16.0\n"
                           : "walls = \"adiabatic\"\n";
    return s;
}

/// Σ m c_p T over every particle (J), collective.
double enthalpy(const simulation::Simulation& sim, double c) {
    const auto& p = sim.particles();
    const auto& T = p[thermal::ParticleFields::of(p).temperature];
    double e = 0;
    for (std::size_t i = 0; i < p.n_owned(); ++i) e += p.mass[i] * c * T[i];
    MPI_Allreduce(MPI_IN_PLACE, &e, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    return e;
}

} // namespace

TEST_CASE("hot and cold grains in an adiabatic box conserve their enthalpy to round-off", "[mpi]") {
    // Every heat step moves heat between pairs only (q_i = −q_j bit for bit, also across
    // ranks: heat_laws.hpp orders each pair), so Σ m c T changes by the round-off of the sums:
    // ~1e-16 per particle per step; 1e-12 relative per step is 4 orders above that and far
    // below the heat moved per step (checked to be ~1e-5 relative, so a missing −q shows).
    const auto c = testing::make_case(hot_cold_mixing(400, false));
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    sim.setup();
    double e0 = enthalpy(sim, 10.0), worst = 0, moved = 0;
    const auto first_T = sim.gather_field("temperature");
    for (int n = 0; n < 400; ++n) {
        sim.step();
        const double e = enthalpy(sim, 10.0);
        worst = std::max(worst, std::abs(e - e0) / e0);
        e0 = e;
    }
    const auto last_T = sim.gather_field("temperature");
    if (world_rank() == 0) {
        REQUIRE(first_T.size() == last_T.size());
        for (std::size_t i = 0; i < first_T.size(); ++i)
            moved = std::max(moved, std::abs(last_T[i] - first_T[i]));
    }
    MPI_Bcast(&moved, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    WARN("enthalpy: worst relative change per step " << worst << "; largest temperature change "
                                                     << moved << " K over 400 steps");
    CHECK(moved > 1.0); // heat flowed
    CHECK(worst < 1e-12);
}

TEST_CASE("the hot-cold mixing bed gives the same temperatures on 1..4 ranks", "[mpi]") {
    // the DEM state agrees to round-off across rank counts (1e-10 relative, tests/mpi); the
    // temperatures follow the same contacts, so the same bound holds for them
    const auto c = testing::make_case(hot_cold_mixing(300, true));
    std::vector<double> ref;
    for (int ranks = 1; ranks <= world_size(); ++ranks) {
        MPI_Comm sub = MPI_COMM_NULL;
        MPI_Comm_split(MPI_COMM_WORLD, world_rank() < ranks ? 0 : MPI_UNDEFINED, world_rank(),
                       &sub);
        std::vector<double> T;
        if (sub != MPI_COMM_NULL) {
            simulation::Simulation sim(c, sub);
            sim.setup();
            for (long k = 0; k < c.time.steps; ++k) sim.step();
            T = sim.gather_field("temperature");
            MPI_Comm_free(&sub);
        }
        if (world_rank() != 0) continue;
        REQUIRE(T.size() > 100);
        if (ranks == 1) {
            ref = T;
            continue;
        }
        double diff = 0, spread = 0;
        for (std::size_t i = 0; i < T.size(); ++i) {
            diff = std::max(diff, std::abs(T[i] - ref[i]));
            spread = std::max(spread, std::abs(ref[i] - 600.0));
        }
        WARN(ranks << " ranks: largest temperature difference " << diff << " K");
        CHECK(spread > 100); // hot and cold are still apart: the test sees the conduction
        CHECK(diff < 1e-10 * 900);
    }
}

namespace {

/// hot_cold_mixing in a closed box of thermal gas at 600 K (x periodic, adiabatic walls for
/// gas and grains): convection (Gunn), contact and gas-lens conduction; fluid step 5e-6 s =
/// 10 DEM steps, a heat step every `every` DEM steps.
testing::Scene hot_cold_in_gas(long steps, int every) {
    testing::Scene s = hot_cold_mixing(steps, false);
    const auto at = s.extra.find("[heat]");
    s.extra = s.extra.substr(0, at) +
              "[gas]\nmodel = \"thermal\"\ncells = [9, 3, 9]\ndt_s = 5e-6\n"
              "viscosity_pa_s = 3.58e-5\nmolar_mass_kg_kmol = 28.013\ntemperature_k = 600.0\n"
              "pressure_pa = 101325.0\ndrag = \"gidaspow\"\npressure_tolerance = 1e-12\n"
              "heat_capacity_j_kg_k = 1121.0\nconductivity_w_m_k = 0.0565\n"
              "x_lo = \"periodic\"\nx_hi = \"periodic\"\ny_lo = \"no_slip\"\ny_hi = \"no_slip\"\n"
              "z_lo = \"no_slip\"\nz_hi = \"no_slip\"\n"
              "[heat]\nmodel = \"particles\"\nconvection = true\n"
              "contact_conduction = \"batchelor_obrien_corrected\"\n"
              "pfp_conduction = \"rong_horio\"\nlens_factor = 1.04\nmin_gap_m = 1e-6\n"
              "every_steps = " +
              std::to_string(every) + "\nwalls = \"adiabatic\"\n";
    return s;
}

} // namespace

TEST_CASE("grains and gas in a closed adiabatic box: the gas gains what the grains lose", "[mpi]") {
    // Per fluid step the grains' Σ m c T changes by −Σ q_fp dt_heat (conduction moves heat
    // between grains only) and the gas's transported enthalpy by the heat the deposit gives
    // it, Σ Q V Δt_f = Σ heat_to_gas: the same numbers summed in another order, so the total
    // is constant to the round-off of the sums (~1e-16 of each; the bound is 1e-12 of the
    // grains' enthalpy, the issue's) while the exchanged heat is ~1e-7 of it per step (checked:
    // a sign error or a lost deposit fails by 5 orders).
    for (int every : {1, 10}) {
        const auto c = testing::make_case(hot_cold_in_gas(200, every));
        simulation::Simulation sim(c, MPI_COMM_WORLD);
        sim.setup();
        double e_prev = enthalpy(sim, 10.0), worst = 0, exchanged = 0;
        int fluid_steps = 0;
        for (int n = 1; n <= 200; ++n) {
            sim.step();
            if (n % 10 != 0) continue;
            const double e = enthalpy(sim, 10.0);
            const auto& heat = sim.last_gas_step().heat;
            CHECK(heat.boundary_conduction == 0.0); // adiabatic, closed
            CHECK(heat.boundary_convection == 0.0);
            const double particles = e - e_prev, gas = heat.enthalpy_change;
            worst = std::max(worst, std::abs(particles + gas) / e);
            exchanged = std::max(exchanged, std::abs(heat.heat_source * heat.dt) / e);
            e_prev = e;
            ++fluid_steps;
        }
        WARN("every " << every << " DEM steps: worst |ΔE_grains + ΔE_gas| / E per fluid step "
                      << worst << ", largest heat exchanged per fluid step / E " << exchanged);
        CHECK(fluid_steps == 20);
        CHECK(exchanged > 1e-9);
        CHECK(worst < 1e-12);
    }
}

TEST_CASE("an explicit conduction step that would overshoot stops the run, naming the remedy",
          "[mpi]") {
    // c_p = 1e-4 J/kg/K: the grains' thermal time m c_p / ΣG is ~3e-8 s, far below the 1 µs
    // conduction step; the guard (every stability.check_every steps) must stop the run with
    // an error on every rank before a temperature goes wild
    testing::Scene s = hot_cold_mixing(200, false);
    s.material = "heat_capacity_j_kg_k = 1e-4\nconductivity_w_m_k = 100.0\n"
                 "youngs_modulus_pa = 5e9\npoisson_ratio = 0.3\n";
    s.extra += "[stability]\ncheck_every = 10\n";
    const auto c = testing::make_case(s);
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    sim.setup();
    try {
        for (int n = 0; n < 200; ++n) sim.step();
        FAIL("no guard stopped the unstable conduction step");
    } catch (const NumericalError& e) {
        const std::string what = e.what();
        CHECK_THAT(what, Catch::Contains("the conduction step of"));
        CHECK_THAT(what, Catch::Contains("reduce heat.every_steps"));
        CHECK(sim.step_count() <= 20);
    }
}
