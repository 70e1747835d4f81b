// Reacting biomass particles through the engine (engine/chemistry wired into Simulation):
// isothermal kinetics against the closed form, Di Blasi shrinkage along the conversion, the
// reaction heat in the particle's energy, the mass the particles release against the mass the
// gas receives (1-4 ranks), a heated particle against an independent ODE solution (scipy), and
// the case file's errors.
#include "support/scene.hpp"

#include "checkpoint/rotation.hpp"
#include "chemistry/reactions.hpp"
#include "coupling/convection.hpp"
#include "coupling/deposition.hpp"
#include "coupling/particle_gas.hpp"
#include "grid/layout.hpp"
#include "service/checkpoints.hpp"
#include "service/gas_state_section.hpp"
#include "service/simulation_state.hpp"
#include "simulation/simulation.hpp"
#include "thermal/temperature.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

using namespace pyrobed;

namespace {

using testing::g17;
using testing::world_rank;

constexpr double pi = std::numbers::pi;
constexpr double R = 8.314;

// The paper's constants (PHYSICS.md §3.5), written out here for the closed forms
constexpr double A1 = 2.8e19, E1 = 242.4e3, H1 = 0.0;
constexpr double A2 = 3.28e14, E2 = 196.5e3, H2 = 255e3;
constexpr double A3 = 1.3e10, E3 = 150.5e3, H3 = -20e3;
constexpr double Y = 0.35;

/// [chemistry] of the paper; zero enthalpies hold T_p (an isothermal run); shrinkage pattern.
std::string chemistry_toml(int pattern, bool heats) {
    const auto reaction = [&](const char* name, double a, double e, double h) {
        return std::string("[chemistry.") + name + "]\npre_exponential_per_s = " + g17(a) +
               "\nactivation_energy_j_mol = " + g17(e) +
               "\nenthalpy_j_kg = " + g17(heats ? h : 0.0) + "\n";
    };
    return std::string("[chemistry]\nmodel = \"pyrolysis\"\nreactive_material = \"grain\"\n"
                       "char_yield = 0.35\nchar_heat_capacity_j_kg_k = 1100.0\n") +
           reaction("primary", A1, E1, H1) + reaction("tar", A2, E2, H2) +
           reaction("char_gas", A3, E3, H3) +
           "[chemistry.shrinkage]\npattern = " + std::to_string(pattern) + "\n";
}

/// Cellulose (600 kg/m³, c_p 2300, k 0.1); its char's c_p (chemistry_toml).
constexpr double rho_c = 600, cp_c = 2300, d0 = 4e-4;
constexpr double cp_char = 1100;
std::string cellulose_thermal() {
    return "heat_capacity_j_kg_k = 2300.0\nconductivity_w_m_k = 0.1\n";
}

/// Cellulose particles of 0.4 mm at rest in a box, no gas, no gravity, at the temperatures
/// given (one particle each, 2 mm apart: no contacts); heat on with no mechanism, so that T_p
/// changes only by the reaction heat; the reaction step is heat.every_steps × dt = 1 ms.
testing::Scene kinetics_scene(const std::vector<double>& temperatures, int pattern, bool heats,
                              long steps) {
    testing::Scene s;
    s.hi[0] = 0.002 * static_cast<double>(temperatures.size() + 1);
    s.hi[1] = s.hi[2] = 0.004;
    s.density = rho_c;
    s.material = cellulose_thermal();
    s.dt = 1e-4; // nothing touches: no contact limits the step
    s.steps = steps;
    for (std::size_t k = 0; k < temperatures.size(); ++k) {
        const double c[3] = {0.002 * static_cast<double>(k + 1), 0.002, 0.002}, v[3] = {0, 0, 0};
        s.inserts +=
            testing::one_particle(c, d0, v) + "temperature_k = " + g17(temperatures[k]) + "\n";
    }
    s.extra = "[stability]\nallow_low_tc_ratio = true\n"
              "[heat]\nmodel = \"particles\"\nconvection = false\ncontact_conduction = \"none\"\n"
              "pfp_conduction = \"none\"\nevery_steps = 10\nwalls = \"adiabatic\"\n" +
              chemistry_toml(pattern, heats);
    return s;
}

struct Closed {
    double cellulose, active, tar, gas, char_mass;
};
/// PHYSICS.md §5: M_c = e^{-k1 t}, M_a = k1/(K - k1)(e^{-k1 t} - e^{-K t}); the converted
/// active mass 1 - M_c - M_a splits k2 : Y k3 : (1 - Y) k3 over K (t = inf: the limit).
Closed closed_form(double T, double t) {
    const double k1 = A1 * std::exp(-E1 / (R * T)), k2 = A2 * std::exp(-E2 / (R * T)),
                 k3 = A3 * std::exp(-E3 / (R * T)), K = k2 + k3;
    const double mc = std::isinf(t) ? 0.0 : std::exp(-k1 * t);
    const double ma = std::isinf(t) ? 0.0 : k1 / (K - k1) * (std::exp(-k1 * t) - std::exp(-K * t));
    const double done = 1.0 - mc - ma;
    return {mc, ma, done * k2 / K, done * (1 - Y) * k3 / K, done * Y * k3 / K};
}

/// Di Blasi's V/V_0 written out (PHYSICS.md §3.6, eq. 41-43) for the test.
double volume_ratio(int pattern, double x, double c) {
    const double a[4][5] = {
        {1, 1, 1, 0.5, 0.5}, {0.3, 0, 0.3, 0.5, 0.5}, {0.5, 0, 0.5, 0.5, 0.5}, {1, 0, 0, 1, 0}};
    const double* p = a[pattern - 1];
    const double vs = p[3] * (x + p[0] * c);
    const double vg = x * p[4] + (1 - x) * p[1] * p[4] + p[2] * (p[3] - vs);
    return vs + vg;
}

/// Per particle (by id, gathered on rank 0) cumulative tar and gas from the recorded rates.
struct Histories {
    std::vector<double> tar, gas;
};

} // namespace

TEST_CASE("isothermal pyrolysis through the engine matches the closed form", "[verification]") {
    // Two particles at 773 K and 723 K, enthalpies 0 (T_p held). The exact step is exact at
    // constant T at any Δt, so the engine's masses differ from the closed form by round-off
    // accumulated over 2000 reaction steps (~1e-14); 1e-6 absolute (the bound) is far
    // above that and far below any error of the scheme (a rate off by 1e-5 relative moves the
    // active mass at 0.1 s by ~1e-6; a tar/char split swapped by 1e-2).
    const long steps = 20000; // 2 s in reaction steps of 1 ms
    const auto cs = testing::make_case(kinetics_scene({773.0, 723.0}, 1, false, steps));
    simulation::Simulation sim(cs, MPI_COMM_WORLD);
    sim.setup();
    REQUIRE(sim.reaction_every() == 10);
    const double dt_r = sim.reaction_dt(), m0 = rho_c * pi / 6 * d0 * d0 * d0;
    Histories h{{0, 0}, {0, 0}};
    double worst = 0;
    int checked = 0;
    const auto check = [&](std::size_t k, double T, double t) {
        const auto c = sim.gather_field("cellulose_mass"), a = sim.gather_field("active_mass"),
                   ch = sim.gather_field("char_mass"), mass = sim.gather_field("mass");
        if (world_rank() != 0) return;
        const Closed e = closed_form(T, t);
        const double got[5] = {c[k] / m0, a[k] / m0, h.tar[k] / m0, h.gas[k] / m0, ch[k] / m0};
        const double want[5] = {e.cellulose, e.active, e.tar, e.gas, e.char_mass};
        for (int q = 0; q < 5; ++q) {
            CHECK(std::abs(got[q] - want[q]) < 1e-6);
            worst = std::max(worst, std::abs(got[q] - want[q]));
        }
        // the particle's mass is its solid masses
        CHECK(std::abs(mass[k] - (c[k] + a[k] + ch[k])) <= 1e-15 * m0);
        ++checked;
    };
    for (long n = 1; n <= steps; ++n) {
        sim.step();
        if (n % 10 == 0) {
            const auto rt = sim.gather_field("rate_tar"), rg = sim.gather_field("rate_char_gas");
            if (world_rank() == 0)
                for (std::size_t k = 0; k < 2; ++k) {
                    h.tar[k] += rt[k] * dt_r;
                    h.gas[k] += (1 - Y) * rg[k] * dt_r;
                }
        }
        if (n == 1000) check(0, 773.0, 0.1);
        if (n == 10000) check(1, 723.0, 1.0);
    }
    check(0, 773.0, std::numeric_limits<double>::infinity()); // K t = 36: the end
    if (world_rank() == 0) {
        CHECK(checked == 3);
        // and the PHYSICS.md §5 table (rounded to 4 decimals: half a unit)
        const auto t = sim.gather_field("temperature");
        CHECK(t[0] == 773.0);
        CHECK(std::abs(h.tar[0] / m0 - 0.9516) < 5e-5);
        WARN("isothermal kinetics in the engine: worst |engine - closed form| = " << worst);
    }
}

TEST_CASE("shrinkage through the engine follows Di Blasi's law along the conversion",
          "[verification]") {
    // One particle at 773 K (T held) per pattern: at every reaction step d/d0 against eq. 41-43
    // from the engine's masses (1e-12: the same formula, rounded differently), and at the end
    // (K t = 27: all active converted to within 1e-11) against the law at the closed form's
    // final char fraction Y k3/K, 1e-4 relative (the bound).
    for (int pattern = 1; pattern <= 4; ++pattern) {
        const long steps = 15000;
        const auto cs = testing::make_case(kinetics_scene({773.0}, pattern, false, steps));
        simulation::Simulation sim(cs, MPI_COMM_WORLD);
        sim.setup();
        const double m0 = rho_c * pi / 6 * d0 * d0 * d0;
        double worst_path = 0;
        int checked = 0;
        for (long n = 1; n <= steps; ++n) {
            sim.step();
            if (n % 500 != 0) continue;
            const auto c = sim.gather_field("cellulose_mass"), a = sim.gather_field("active_mass"),
                       ch = sim.gather_field("char_mass");
            const auto& p = sim.particles();
            double r = p.n_owned() ? p.radius[0] : 0.0;
            MPI_Allreduce(MPI_IN_PLACE, &r, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
            if (world_rank() != 0) continue;
            const double want = std::cbrt(volume_ratio(pattern, (c[0] + a[0]) / m0, ch[0] / m0));
            worst_path = std::max(worst_path, std::abs(2 * r / d0 - want) / want);
            ++checked;
        }
        const auto& p = sim.particles();
        double r = p.n_owned() ? p.radius[0] : 0.0;
        MPI_Allreduce(MPI_IN_PLACE, &r, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
        const Closed e = closed_form(773.0, std::numeric_limits<double>::infinity());
        const double final_want = std::cbrt(volume_ratio(pattern, 0.0, e.char_mass));
        CHECK(checked == (world_rank() == 0 ? 30 : 0));
        CHECK(worst_path < 1e-12);
        CHECK(std::abs(2 * r / d0 - final_want) / final_want < 1e-4);
        if (pattern == 1) CHECK(2 * r == Approx(d0).epsilon(1e-15));
        if (world_rank() == 0)
            WARN("pattern " << pattern << ": final d/d0 = " << 2 * r / d0 << " (law at char "
                            << e.char_mass << ": " << final_want << "), worst along the path "
                            << worst_path);
    }
}

TEST_CASE("the reaction heat changes the particle's enthalpy by exactly the heat released",
          "[verification]") {
    // T_p changes only by the reaction heat here: Σ C ΔT over every reaction step (C the
    // composition's capacity (M_c + M_a) c_p + M_char c_p,char after the step, the capacity the
    // engine uses) equals the Σ Q the engine reports, to round-off (1e-12 relative over 1500
    // steps); the paper's scheme is endothermic (T falls).
    const long steps = 15000;
    const auto cs = testing::make_case(kinetics_scene({773.0, 723.0}, 4, true, steps));
    simulation::Simulation sim(cs, MPI_COMM_WORLD);
    sim.setup();
    auto t_prev = sim.gather_field("temperature");
    double enthalpy = 0;
    int steps_checked = 0;
    for (long n = 1; n <= steps; ++n) {
        sim.step();
        if (n % 10 != 0) continue;
        const auto t = sim.gather_field("temperature"), mc = sim.gather_field("cellulose_mass"),
                   ma = sim.gather_field("active_mass"), mch = sim.gather_field("char_mass");
        if (world_rank() == 0) {
            for (std::size_t k = 0; k < t.size(); ++k)
                enthalpy += ((mc[k] + ma[k]) * cp_c + mch[k] * cp_char) * (t[k] - t_prev[k]);
            t_prev = t;
            ++steps_checked;
        }
    }
    double q = sim.reaction_sums().heat_j;
    MPI_Allreduce(MPI_IN_PLACE, &q, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    if (world_rank() == 0) {
        CHECK(steps_checked == 1500);
        CHECK(q < 0);
        CHECK(std::abs(enthalpy - q) <= 1e-12 * std::abs(q));
        CHECK(t_prev[0] < 773.0);
        WARN("reaction heat: Σ Q = " << q << " J, Σ C ΔT = " << enthalpy
                                     << " J; final T = " << t_prev[0] << ", " << t_prev[1] << " K");
    }
}

namespace {

/// Reactive cellulose particles on a lattice (spacing 1 mm > d: no contacts) at 773 K in a
/// thermal N2/tar/gas mixture at 773 K with convection, outlet at the top; no gravity.
testing::Scene release_scene(long steps, int pattern) {
    testing::Scene s;
    s.hi[0] = 0.008;
    s.hi[1] = 0.008;
    s.hi[2] = 0.016;
    s.density = rho_c;
    s.material = cellulose_thermal();
    s.dt = 1e-5;
    s.steps = steps;
    s.skin = 1e-4;
    const double lo[3] = {0.0005, 0.0005, 0.002}, hi[3] = {0.0075, 0.0075, 0.012};
    s.inserts = "[[insert]]\nkind = \"lattice\"\nmaterial = \"grain\"\ndiameter_m = 0.0004\n"
                "box_lo_m = " +
                testing::vec(lo) + "\nbox_hi_m = " + testing::vec(hi) +
                "\nspacing_m = 0.001\ntemperature_k = 773.0\n";
    s.extra =
        std::string("[stability]\nallow_low_tc_ratio = true\n") +
        "[gas]\nmodel = \"thermal\"\nspecies = \"n2_tar_gas\"\n"
        "diffusivity_m2_s = 1.65e-5\ndiffusivity_reference_temperature_k = 298.2\n"
        "diffusivity_temperature_exponent = 1.75\ncells = [6, 6, 12]\ndt_s = 1e-4\n"
        "viscosity_pa_s = 3.58e-5\nmolar_mass_kg_kmol = 28.013\ntemperature_k = 773.0\n"
        "pressure_pa = 101325.0\ndrag = \"gidaspow\"\n"
        "heat_capacity_j_kg_k = 1121.0\nconductivity_w_m_k = 0.0565\n"
        "x_lo = \"no_slip\"\nx_hi = \"no_slip\"\ny_lo = \"no_slip\"\ny_hi = \"no_slip\"\n"
        "z_lo = \"no_slip\"\nz_hi = \"pressure_outlet\"\nz_hi_pressure_pa = 101325.0\n"
        "[gas.species_properties.tar]\nmolar_mass_kg_kmol = 100.0\n"
        "heat_capacity_j_kg_k = 2500.0\nviscosity_pa_s = 3.0e-5\nconductivity_w_m_k = 0.0258\n"
        "[gas.species_properties.gas]\nmolar_mass_kg_kmol = 30.0\n"
        "heat_capacity_j_kg_k = 1100.0\nviscosity_pa_s = 3.0e-5\nconductivity_w_m_k = 0.0258\n"
        "[heat]\nmodel = \"particles\"\nconvection = true\ncontact_conduction = \"none\"\n"
        "pfp_conduction = \"none\"\nevery_steps = 1\nwalls = \"adiabatic\"\n" +
        chemistry_toml(pattern, true);
    return s;
}

} // namespace

TEST_CASE("the mass the particles release is the mass the gas receives, on any rank count",
          "[mpi]") {
    // Every fluid step: Σ over particles of the tar and gas released = Σ over the owned cells
    // of R V Δt_f (mass and each species), summed over the ranks. The deposit's weights sum to
    // 1 per particle and the reverse sum moves ghost cells to their owners, so the two agree to
    // the rounding of the products and additions: 1e-13 relative (measured ~1e-16). Pattern 4
    // shrinks the particles (radius and mass to ghosts every step); at 3 ranks the gas blocks
    // differ from the particles' (the sources cross between the layouts).
    {
        const long steps = 300; // 30 fluid steps
        const auto cs = testing::make_case(release_scene(steps, 4));
        simulation::Simulation sim(cs, MPI_COMM_WORLD);
        sim.setup();
        REQUIRE(sim.global_particles() == 7 * 7 * 10);
        double released_prev = 0, worst = 0, total = 0;
        int checked = 0;
        for (long n = 1; n <= steps; ++n) {
            sim.step();
            if (n % 10 != 0) continue;
            const auto& s = sim.reaction_sums();
            const auto got = sim.gas()->released_mass_received();
            double v[6] = {s.tar + s.gas, s.tar, s.gas, got[0], got[1], got[2]};
            MPI_Allreduce(MPI_IN_PLACE, v, 6, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
            const double released = v[0] - released_prev;
            released_prev = v[0];
            REQUIRE(released > 0);
            worst = std::max(worst, std::abs(v[3] - released) / released);
            total += v[3];
            ++checked;
            CHECK(std::abs(v[3] - released) <= 1e-13 * released);
            CHECK(std::abs(v[4] + v[5] - v[3]) <= 1e-13 * released);
        }
        // the solids lost what was released (Σ over the steps)
        double sums[2] = {sim.reaction_sums().solid_loss,
                          sim.reaction_sums().tar + sim.reaction_sums().gas};
        MPI_Allreduce(MPI_IN_PLACE, sums, 2, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
        CHECK(checked == 30);
        CHECK(std::abs(sums[0] - sums[1]) <= 1e-13 * sums[1]);
        const double m0 = rho_c * pi / 6 * d0 * d0 * d0 * 490;
        if (world_rank() == 0)
            WARN("thermal gas with species, "
                 << testing::world_size() << " ranks: released " << total / m0
                 << " of the solid mass in " << sim.time() << " s, worst |received - released| / "
                 << "released per fluid step " << worst << ", continuity residual "
                 << sim.last_gas_step().continuity_residual
                 << (sim.gas()->shares_blocks() ? ", shared blocks" : ", gas blocks differ"));
    }
}

TEST_CASE("one cellulose particle heated by hot N2 against an independent ODE solution",
          "[verification]") {
    // The engine's reaction and convection kernels in the order of the step (reactions, then
    // the convective exchange at the new T_p, then T_p += Δt q / C with the composition's
    // C = (M_c + M_a) c_p + M_char c_p,char), for one particle of
    // the paper's cellulose (0.4 mm, 600 kg/m³, 300 K) alone in N2 at 773 K (ε_f = 1, at rest:
    // Nu = 2), shrinking with pattern 4, over 3 s in fluid steps of 1e-4 s. The convection
    // kernel alone, not a gas scene: a resting particle's own release blows gas past it, and
    // Gunn's Re^0.2 makes even Re = 1e-3 a 16 % change of Nu, so a gas scene's reference
    // would need the engine's slip. The reference (single_particle_ode.py, scipy Radau at
    // rtol 1e-10) integrates the same equations as one ODE system; the engine's explicit heat
    // step and T_p held over each kinetic step are first order in Δt: with |dT/dt| up to
    // ~1e3 K/s and rates changing by E/(R T²) ≈ 5 %/K, the expected deviation is ~1e-4 of
    // T_f - T0; the bound 1e-3 (the issue's) on T and on the conversion catches a wrong heat
    // capacity, heat sign or area (each > 1e-2).
    particles::ParticleStore p;
    const auto tf = thermal::ParticleFields::declare(p);
    const auto cf = chemistry::ParticleFields::declare(p);
    const double m0 = rho_c * pi / 6 * d0 * d0 * d0;
    p.add(1, 0, d0 / 2, m0, {0, 0, 0}, {});
    p[tf.temperature][0] = 300.0;
    chemistry::init_new_particle(p, cf, 0, true);
    chemistry::ReactionParams rp;
    rp.material = 0;
    rp.kinetics = {{A1, E1, H1}, {A2, E2, H2}, {A3, E3, H3}, Y};
    rp.heat_capacity = cp_c;
    rp.char_heat_capacity = cp_char;
    rp.shrinkage = chemistry::shrinkage_pattern(4);
    const coupling::GasHeatProperties gas{3.58e-5, 1121.0, 0.0565};
    const double dt = 1e-4, t_end = 3.0, T_f = 773.0;
    const std::vector<double> inv_c{1.0 / cp_c};
    const thermal::CompositionCapacity composition{
        0, &p[cf.cellulose], &p[cf.active], &p[cf.char_mass], cp_c, cp_char};
    std::vector<double> g(1);
    const std::string csv = "single_particle_" + std::to_string(world_rank()) + ".csv";
    {
        std::ofstream out(csv);
        out << "t,T,cellulose,active,char\n";
        out.precision(17);
        const long n = std::lround(t_end / dt);
        for (long k = 1; k <= n; ++k) {
            chemistry::react(p, cf, p[tf.temperature], rp, dt);
            const double hA =
                coupling::gas_particle_conductance(1.0, 0.44, {}, 2 * p.radius[0], gas.viscosity,
                                                   gas.conductivity, gas.prandtl_cbrt());
            p[tf.heat_convection][0] = hA * (T_f - p[tf.temperature][0]);
            g[0] = hA;
            thermal::advance_temperature(p, p[tf.temperature], {&p[tf.heat_convection]}, inv_c, g,
                                         dt, &composition);
            if (k % 20 == 0)
                out << k * dt << "," << p[tf.temperature][0] << "," << p[cf.cellulose][0] / m0
                    << "," << p[cf.active][0] / m0 << "," << p[cf.char_mass][0] / m0 << "\n";
        }
    }
    REQUIRE(p.radius[0] < 0.3 * d0); // pattern 4 shrank it (final d/d0 ≈ 0.26)
    const std::string cmd = "/usr/bin/python3 " PYROBED_TEST_DIR "/single_particle_ode.py " + csv;
    CHECK(std::system(cmd.c_str()) == 0);
}

TEST_CASE("the releases carry their momentum and enthalpy to the gas, on any rank count", "[mpi]") {
    // The coupling alone (coupling/particle_gas.hpp): 3000 particles with random velocities,
    // temperatures and releases on a 10 x 4 x 12 grid (periodic in x), a gas temperature that
    // varies by cell. Momentum: Σ over the owned faces of S V_cell (no drag sums: S is the
    // releases' momentum alone) = Σ_i (m_tar + m_gas) v_i / Δt. Enthalpy: Σ over the owned
    // cells of Q V = −Σ_i q_conv,i (the convection, checked by the heat tests) + Σ_i Σ_c W_c
    // (m_tar c_tar + m_gas c_gas)(T_i − T_c)/Δt, the latter from the DPVM stencils written
    // out (DpvmMapper::stencil). Round-off: 1e-12 of the sum of the absolute terms.
    const grid::GridGeometry g{{0, 0, 0}, {0.010, 0.004, 0.012}, {10, 4, 12}};
    const std::array<bool, 3> periodic{true, false, false};
    auto dec = grid::make_decomposition(g, periodic, 0.0006, MPI_COMM_WORLD);
    const auto u01 = [](std::uint64_t id, std::uint64_t k) {
        std::uint64_t z = id * 0x9E3779B97F4A7C15ull + k * 0xBF58476D1CE4E5B9ull + 1;
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        return static_cast<double>(z >> 11) * 0x1.0p-53;
    };
    const int N = 3000;
    std::vector<Vec3> xs(N);
    for (std::uint64_t i = 0; i < N; ++i)
        xs[i] = {g.hi.x * u01(i, 0), 0.00025 + 0.0035 * u01(i, 1), 0.00025 + 0.0115 * u01(i, 2)};
    if (testing::world_size() > 1)
        dec.set_cuts(dec.plan(dec.histogram(xs, xs.size(), false), {0, 0, 0}));
    const grid::Layout layout(g, dec, 2);
    particles::ParticleStore p;
    const auto cf = coupling::ParticleFields::declare(p);
    const auto tf = thermal::ParticleFields::declare(p);
    std::vector<double> tar, gasm;
    for (std::uint64_t i = 0; i < N; ++i) {
        if (dec.owner(xs[i]) != dec.rank()) continue;
        p.add(i + 1, 0, 0.00025, 1e-7, xs[i], {u01(i, 3) - 0.5, u01(i, 4) - 0.5, u01(i, 5) - 0.5});
        p[tf.temperature].back() = 600 + 300 * u01(i, 6);
        tar.push_back(1e-10 * u01(i, 7));
        gasm.push_back(1e-11 * u01(i, 8));
    }
    for (std::size_t i = 0; i < p.n_owned(); ++i) {
        p[cf.gas_volume_fraction][i] = 0.9;
        p[cf.gas_density][i] = 0.44;
    }
    coupling::ParticleGasCoupling cpl(layout, coupling::drag_law_from_name("gidaspow"), 1, 3.58e-5,
                                      cf);
    cpl.map(p);
    const double dt = 1e-5, ct = 2500, cg = 1100;
    grid::Field rm(layout, grid::Stagger::cell), rt(layout, grid::Stagger::cell),
        rg(layout, grid::Stagger::cell), T(layout, grid::Stagger::cell),
        Q(layout, grid::Stagger::cell);
    coupling::MassReleases rel{tar, gasm, dt, &rm, &rt, &rg, ct, cg};
    std::array<grid::Field, 3> kf{grid::Field(layout, grid::Stagger::face_x),
                                  grid::Field(layout, grid::Stagger::face_y),
                                  grid::Field(layout, grid::Stagger::face_z)},
        sf{grid::Field(layout, grid::Stagger::face_x), grid::Field(layout, grid::Stagger::face_y),
           grid::Field(layout, grid::Stagger::face_z)};
    cpl.deposit_exchange(p, kf, sf, nullptr, &rel);
    // momentum: Σ faces S V = Σ_i R_i v_i
    for (int d = 0; d < 3; ++d) {
        double gas = 0, part = 0, scale = 0;
        const auto ud = static_cast<std::size_t>(d);
        grid::Field::for_each(
            sf[ud].owned(), [&](int i, int j, int k) { gas += sf[ud](i, j, k) * g.cell_volume(); });
        for (std::size_t i = 0; i < p.n_owned(); ++i) {
            part += (tar[i] + gasm[i]) / dt * p.v[i][d];
            scale += (tar[i] + gasm[i]) / dt * std::abs(p.v[i][d]);
        }
        double v[3] = {gas, part, scale};
        MPI_Allreduce(MPI_IN_PLACE, v, 3, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
        INFO("axis " << d);
        CHECK(std::abs(v[0] - v[1]) <= 1e-12 * v[2]);
        CHECK(v[2] > 0);
    }
    // enthalpy: a gas temperature per cell (ghosts included: the stencils read them)
    grid::Field::for_each(T.allocated(), [&](int i, int j, int k) {
        T(i, j, k) = 500 + 10 * (((i % 10) + 10) % 10) + 20 * j + 5 * k; // periodic in x
    });
    const coupling::GasHeatProperties gp{3.58e-5, 1121.0, 0.0565};
    std::vector<double> cond(p.n_owned());
    cpl.exchange_heat(p, tf, gp, &T, 0.0, &Q, cond, &rel);
    const coupling::DpvmMapper mapper(g, periodic);
    double want = 0, scale = 0, got = 0, conv = 0;
    for (std::size_t i = 0; i < p.n_owned(); ++i) {
        const auto st = mapper.stencil(p.x[i], p.radius[i]);
        const double mcp = (tar[i] * ct + gasm[i] * cg) / dt;
        for (int k = 0; k < st.count; ++k) {
            const auto c = st.cell[static_cast<std::size_t>(k)];
            const double w = st.weight[static_cast<std::size_t>(k)];
            // the cell's temperature from the formula (periodic x wraps)
            const int cx = ((c[0] % g.n[0]) + g.n[0]) % g.n[0];
            const double tc = 500 + 10 * cx + 20 * c[1] + 5 * c[2];
            const double term = w * mcp * (p[tf.temperature][i] - tc);
            want += term;
            scale += std::abs(term);
        }
        conv += p[tf.heat_convection][i]; // the particles' convective heat (gas gets −Σ)
    }
    grid::Field::for_each(Q.owned(),
                          [&](int i, int j, int k) { got += Q(i, j, k) * g.cell_volume(); });
    double v[4] = {got, want, scale, conv};
    MPI_Allreduce(MPI_IN_PLACE, v, 4, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    CHECK(v[2] > 0);
    CHECK(std::abs(v[0] - (v[1] - v[3])) <= 1e-12 * (v[2] + std::abs(v[3])));
    if (world_rank() == 0)
        WARN("release enthalpy to the gas " << v[1] << " W, convection to the gas " << -v[3]
                                            << " W, Σ Q V = " << v[0] << " W");
}

TEST_CASE("a reactive gas scene gives the same particles on 1 and on P ranks", "[mpi]") {
    // The release scene (thermal gas, pattern 4) for 20 fluid steps on all ranks and on rank 0
    // alone: the particle sums and the reactions are rank-local and per particle; the ranks
    // differ only through the gas (the pressure solver's tolerance and the order of the
    // reverse sums), which reaches T_p by convection and the masses through T_p. Measured:
    // bitwise equal at 2 and 4 ranks, 1.6e-14 (char) at 3; bound 1e-10 (the checkpoint tests'
    // bound for another rank count).
    const auto c = testing::make_case(release_scene(200, 4));
    const char* fields[] = {"cellulose_mass", "active_mass", "char_mass", "radius", "temperature"};
    std::vector<std::vector<double>> all;
    {
        simulation::Simulation sim(c, MPI_COMM_WORLD);
        sim.setup();
        for (int k = 0; k < 200; ++k) sim.step();
        for (const char* f : fields) all.push_back(sim.gather_field(f));
    }
    MPI_Comm solo = MPI_COMM_NULL;
    MPI_Comm_split(MPI_COMM_WORLD, world_rank() == 0 ? 0 : MPI_UNDEFINED, 0, &solo);
    if (solo == MPI_COMM_NULL) return;
    simulation::Simulation one(c, solo);
    one.setup();
    for (int k = 0; k < 200; ++k) one.step();
    double worst[5] = {0, 0, 0, 0, 0};
    for (std::size_t q = 0; q < 5; ++q) {
        const auto v = one.gather_field(fields[q]);
        REQUIRE(v.size() == all[q].size());
        double scale = 0;
        for (double x : v) scale = std::max(scale, std::abs(x));
        for (std::size_t i = 0; i < v.size(); ++i)
            worst[q] = std::max(worst[q], std::abs(v[i] - all[q][i]) / scale);
    }
    MPI_Comm_free(&solo);
    WARN(testing::world_size() << " ranks against 1: largest difference / largest value: cellulose "
                               << worst[0] << ", active " << worst[1] << ", char " << worst[2]
                               << ", radius " << worst[3] << ", temperature " << worst[4]);
    for (double w : worst) CHECK(w < 1e-10);
}

TEST_CASE("a shrinking dense bed gives the same particles on 1 and on P ranks", "[mpi]") {
    // testing::mixing_scene (a sheared frictional bed, periodic in x, contacts across the rank
    // boundaries) of reactive grains at 900 K shrinking with pattern 4, a reaction step every
    // DEM step: over 300 steps (0.15 ms) a grain loses ~14 % of its mass and ~5 % of its
    // radius. The pair forces read the ghosts' radius and mass, so ghosts that kept their
    // values of the last list build would make the two ranks of a cross-rank pair disagree
    // (and the P-rank run differ from the 1-rank run by far more than round-off; measured
    // with the ghost mode left at_build: 8e-4 in x, 0.18 in v). Bound: 1e-10 relative, the mixing
    // bed's rank-invariance bound (tests/mpi).
    testing::Scene s = testing::mixing_scene(300);
    s.material = cellulose_thermal();
    const auto at = s.inserts.find("velocity = ");
    s.inserts.insert(at, "temperature_k = 900.0\n");
    s.extra += "[heat]\nmodel = \"particles\"\nconvection = false\ncontact_conduction = \"none\"\n"
               "pfp_conduction = \"none\"\nevery_steps = 1\nwalls = \"adiabatic\"\n" +
               chemistry_toml(4, true);
    const auto c = testing::make_case(s);
    std::vector<double> r_all;
    simulation::GatheredState g_all;
    {
        simulation::Simulation sim(c, MPI_COMM_WORLD);
        sim.setup();
        for (int k = 0; k < 300; ++k) sim.step();
        g_all = sim.gather();
        r_all = sim.gather_field("radius");
        const auto m = sim.gather_field("mass");
        if (world_rank() == 0) {
            const double m0 = 2500 * pi / 6 * 1e-9;
            CHECK(m[0] < 0.9 * m0); // it reacted
            CHECK(r_all[0] < 0.97 * 0.5e-3);
            WARN("shrinking bed: particle 1 at " << m[0] / m0 << " of its mass, "
                                                 << r_all[0] / 0.5e-3 << " of its radius");
        }
    }
    MPI_Comm solo = MPI_COMM_NULL;
    MPI_Comm_split(MPI_COMM_WORLD, world_rank() == 0 ? 0 : MPI_UNDEFINED, 0, &solo);
    if (solo == MPI_COMM_NULL) return;
    simulation::Simulation one(c, solo);
    one.setup();
    for (int k = 0; k < 300; ++k) one.step();
    const auto g1 = one.gather();
    const auto r1 = one.gather_field("radius");
    MPI_Comm_free(&solo);
    REQUIRE(g1.id == g_all.id);
    const double ex = testing::max_rel(g_all.x, g1.x), ev = testing::max_rel(g_all.v, g1.v);
    double er = 0;
    for (std::size_t i = 0; i < r1.size(); ++i)
        er = std::max(er, std::abs(r1[i] - r_all[i]) / r1[i]);
    WARN("shrinking bed, " << testing::world_size() << " ranks against 1: x " << ex << ", v " << ev
                           << ", radius " << er);
    CHECK(ex < 1e-10);
    CHECK(ev < 1e-10);
    CHECK(er < 1e-10);
}

TEST_CASE("a bad particle state in the reaction step stops every rank at the next guard", "[mpi]") {
    // After the first fluid step, T_p = -1 K on one particle of the last rank: integrate()
    // refuses it at the next reaction step (step 20) on that rank only; the problem is recorded,
    // that rank releases nothing more, and the guard (stability.check_every = 100 steps) agrees
    // it: every rank throws the same NumericalError (no rank waits alone in a collective).
    // (Injected after the first fluid step: a gas at rest with no source at all is the pressure
    // solver's degenerate case, a relative tolerance on ||b|| ~ 1e-12.)
    const auto c = testing::make_case(release_scene(300, 1));
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    sim.setup();
    for (int k = 0; k < 15; ++k) sim.step();
    auto& p = sim.particles();
    const auto tf = thermal::ParticleFields::of(p);
    if (world_rank() == testing::world_size() - 1 && p.n_owned() > 0)
        p[tf.temperature][p.n_owned() - 1] = -1.0;
    std::string message;
    long steps = 15;
    try {
        for (; steps < 300; ++steps) sim.step();
    } catch (const NumericalError& e) {
        message = e.what();
    }
    CHECK(steps < 100);
    CHECK_THAT(message, Catch::Contains("reaction step at step 20") &&
                            Catch::Contains("the temperature must be finite and > 0 K"));
}

TEST_CASE("a reactive gas scene continues bitwise from a checkpoint", "[mpi]") {
    // The chemistry fields (masses, d0, M_w0, rates) are checkpointed; the releases are
    // recomputed by the next reaction step before any deposit reads them. A checkpoint after 5
    // fluid steps, resumed on the same rank count, must reproduce the uninterrupted run bit for
    // bit (positions, velocities, masses, radii, temperatures) 7 fluid steps later.
    namespace fs = std::filesystem;
    const auto c = testing::make_case(release_scene(120, 4));
    const fs::path dir = fs::absolute("ckpt_reacting_np" + std::to_string(testing::world_size()));
    if (world_rank() == 0) {
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    const char* fields[] = {"cellulose_mass", "active_mass", "char_mass",
                            "radius",         "mass",        "temperature"};
    simulation::Simulation whole(c, MPI_COMM_WORLD);
    whole.setup();
    for (int k = 0; k < 120; ++k) whole.step();
    const auto ref = whole.gather();
    std::vector<std::vector<double>> ref_fields;
    for (const char* f : fields) ref_fields.push_back(whole.gather_field(f));
    {
        simulation::Simulation first(c, MPI_COMM_WORLD);
        first.setup();
        for (int k = 0; k < 50; ++k) first.step();
        service::StateRegistry reg;
        reg.add(service::simulation_section(first, MPI_COMM_WORLD));
        reg.add(service::gas_section(first));
        service::write_checkpoint(dir, first.step_count(), first.time(), reg, c.resolved_toml, 3,
                                  MPI_COMM_WORLD);
    }
    const auto found = checkpoint::find_newest_valid(dir, MPI_COMM_WORLD);
    REQUIRE(found.found);
    simulation::Simulation second(c, MPI_COMM_WORLD);
    service::StateRegistry reg;
    reg.add(service::simulation_section(second, MPI_COMM_WORLD));
    reg.add(service::gas_section(second));
    service::read_checkpoint(found.found->path, reg, MPI_COMM_WORLD);
    REQUIRE(second.step_count() == 50);
    for (int k = 0; k < 70; ++k) second.step();
    const auto got = second.gather();
    std::vector<std::vector<double>> got_fields;
    for (const char* f : fields) got_fields.push_back(second.gather_field(f));
    if (world_rank() == 0) {
        REQUIRE(got.id == ref.id);
        CHECK(testing::max_rel(ref.x, got.x) == 0.0);
        CHECK(testing::max_rel(ref.v, got.v) == 0.0);
        for (std::size_t q = 0; q < ref_fields.size(); ++q) {
            INFO(fields[q]);
            CHECK(got_fields[q] == ref_fields[q]);
        }
        CHECK(ref_fields[0][0] < ref_fields[4][0]); // it reacted
    }
}

TEST_CASE("only the reactive material reacts; a new particle starts as pure cellulose", "[unit]") {
    particles::ParticleStore p;
    const auto tf = thermal::ParticleFields::declare(p);
    const auto cf = chemistry::ParticleFields::declare(p);
    const double m0 = rho_c * pi / 6 * d0 * d0 * d0, m_sand = 2e-7;
    p.add(1, 0, d0 / 2, m0, {0, 0, 0}, {});
    p.add(2, 1, 2.6e-4, m_sand, {1e-3, 0, 0}, {});
    for (std::size_t i = 0; i < 2; ++i) {
        p[tf.temperature][i] = 773.0;
        chemistry::init_new_particle(p, cf, i, p.material[i] == 0);
    }
    CHECK(p[cf.cellulose][0] == m0);
    CHECK(p[cf.initial_wood_mass][0] == m0);
    CHECK(p[cf.initial_diameter][0] == d0);
    CHECK(p[cf.cellulose][1] == 0.0);
    CHECK(p[cf.initial_wood_mass][1] == 0.0);
    chemistry::ReactionParams rp;
    rp.material = 0;
    rp.kinetics = {{A1, E1, H1}, {A2, E2, H2}, {A3, E3, H3}, Y};
    rp.heat_capacity = cp_c;
    rp.char_heat_capacity = cp_char;
    rp.shrinkage = chemistry::shrinkage_pattern(2);
    const auto t = chemistry::react(p, cf, p[tf.temperature], rp, 0.01);
    CHECK(t.particles == 1);
    CHECK(p.mass[0] < m0);
    CHECK(p.radius[0] < d0 / 2);
    CHECK(p.inv_mass[0] == 1.0 / p.mass[0]);
    CHECK(p.inv_inertia[0] == 1.0 / (0.4 * p.mass[0] * p.radius[0] * p.radius[0]));
    CHECK(p[tf.temperature][0] < 773.0); // endothermic
    CHECK(t.tar + t.gas == Approx(m0 - p.mass[0]).epsilon(1e-14));
    // the sand: untouched
    CHECK(p.mass[1] == m_sand);
    CHECK(p.radius[1] == 2.6e-4);
    CHECK(p[tf.temperature][1] == 773.0);
    CHECK(p[cf.tar_released][1] == 0.0);
    // a bad state names the particle
    p[tf.temperature][0] = -1.0;
    CHECK_THROWS_WITH(chemistry::react(p, cf, p[tf.temperature], rp, 0.01),
                      Catch::Contains("particle 1:") && Catch::Contains("temperature"));
}

TEST_CASE("a reacting particle's heat capacity is its composition's", "[unit]") {
    // C = (M_c + M_a) c_p + M_char c_p,char (PHYSICS.md §3.4-3.5). The heat step: a particle of
    // known composition receiving the heat Q = Δt q from T = 0 K gets T = Q / C, two roundings
    // (dt / C, then × q): 1e-14 relative. A pure-char particle heats c_p / c_p,char = 2300/1100
    // times faster than a pure-cellulose one of the same mass. A particle of another material
    // keeps the bits of dt (1/m)(1/c_p) q.
    particles::ParticleStore p;
    const auto tf = thermal::ParticleFields::declare(p);
    const auto cf = chemistry::ParticleFields::declare(p);
    const double m = 2e-8, cp_sand = 800;
    const std::array<std::array<double, 3>, 3> composition{
        {{0.5 * m, 0.3 * m, 0.2 * m}, {0.0, 0.0, m}, {m, 0.0, 0.0}}}; // mixed, char, cellulose
    for (std::size_t i = 0; i < 3; ++i) {
        p.add(i + 1, 0, d0 / 2, m, {0.001 * static_cast<double>(i), 0, 0}, {});
        p[cf.cellulose][i] = composition[i][0];
        p[cf.active][i] = composition[i][1];
        p[cf.char_mass][i] = composition[i][2];
    }
    p.add(4, 1, d0 / 2, 3e-8, {0.003, 0, 0}, {}); // sand
    const double dt = 1e-4, q = 0.37;             // W
    for (std::size_t i = 0; i < 4; ++i) {
        p[tf.temperature][i] = 0.0;
        p[tf.heat_convection][i] = q;
    }
    const std::vector<double> inv_c{1.0 / cp_c, 1.0 / cp_sand}, g(4, 0.0);
    const thermal::CompositionCapacity cc{0,    &p[cf.cellulose], &p[cf.active], &p[cf.char_mass],
                                          cp_c, cp_char};
    thermal::advance_temperature(p, p[tf.temperature], {&p[tf.heat_convection]}, inv_c, g, dt, &cc);
    auto& T = p[tf.temperature];
    const double Q = dt * q;
    const double c_mixed = (0.8 * m) * cp_c + (0.2 * m) * cp_char; // 1.76e-5 J/K
    CHECK(std::abs(T[0] - Q / c_mixed) <= 1e-14 * (Q / c_mixed));
    CHECK(std::abs(T[1] - Q / (m * cp_char)) <= 1e-14 * (Q / (m * cp_char)));
    CHECK(std::abs(T[2] - Q / (m * cp_c)) <= 1e-14 * (Q / (m * cp_c)));
    CHECK(std::abs(T[1] / T[2] - cp_c / cp_char) <= 1e-14 * (cp_c / cp_char));
    CHECK(T[3] == dt * p.inv_mass[3] * (1.0 / cp_sand) * q); // the material path, bitwise
    CHECK(T[0] > 0.0);

    // The reaction step: T_p += Q / C' with C' after the step, and the budget's mass-loss
    // enthalpy (C − C') θ closes C' θ' = C θ + Q − (C − C') θ (θ = T_p − T_ref). The
    // reference recomputes C, C' from the masses before and after; T_p = 773 K and ΔT ~ 1 K,
    // so ΔT itself is good to a few ulps of T_p: 1e-15 × T_p.
    chemistry::ReactionParams rp;
    rp.material = 0;
    rp.kinetics = {{A1, E1, H1}, {A2, E2, H2}, {A3, E3, H3}, Y};
    rp.heat_capacity = cp_c;
    rp.char_heat_capacity = cp_char;
    rp.reference_temperature = 700.0;
    std::array<double, 3> c_before{}, t_before{};
    for (std::size_t i = 0; i < 3; ++i) {
        T[i] = 773.0;
        t_before[i] = T[i];
        c_before[i] = (p[cf.cellulose][i] + p[cf.active][i]) * cp_c + p[cf.char_mass][i] * cp_char;
    }
    const double dt_r = 0.01;
    const auto tot = chemistry::react(p, cf, p[tf.temperature], rp, dt_r);
    REQUIRE(tot.particles == 3);
    double loss = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
        const double c_after =
            (p[cf.cellulose][i] + p[cf.active][i]) * cp_c + p[cf.char_mass][i] * cp_char;
        const double heat = p[cf.reaction_heat][i] * dt_r;
        if (i != 1) CHECK(heat < 0.0); // the pure-char particle does not react
        CHECK(std::abs((T[i] - t_before[i]) - heat / c_after) <= 1e-15 * t_before[i]);
        loss += (c_before[i] - c_after) * (t_before[i] - rp.reference_temperature);
        scale += c_before[i] * (t_before[i] - rp.reference_temperature);
        if (i == 1)
            CHECK(c_after == c_before[i]); // pure char: nothing reacts
        else
            CHECK(c_after < c_before[i]);
    }
    CHECK(loss > 0.0);
    CHECK(std::abs(tot.mass_loss_enthalpy - loss) <= 1e-14 * scale);
}

TEST_CASE("bad [chemistry] input gives clear errors", "[unit]") {
    const auto scene = [](const std::string& chem, bool heat = true) {
        testing::Scene s = kinetics_scene({773.0}, 1, true, 10);
        if (!heat) {
            s.extra = "[stability]\nallow_low_tc_ratio = true\n";
            s.inserts = testing::one_particle(std::array<double, 3>{0.002, 0.002, 0.002}.data(), d0,
                                              std::array<double, 3>{0, 0, 0}.data());
            s.material.clear();
        }
        const auto at = s.extra.find("[chemistry]");
        if (at != std::string::npos) s.extra = s.extra.substr(0, at);
        s.extra += chem;
        return testing::case_text(s);
    };
    const auto error_of = [](const std::string& text) -> std::string {
        try {
            simulation::parse_case(text, "bad.toml", {});
        } catch (const InputError& e) {
            return e.what();
        }
        return "";
    };
    const std::string good = chemistry_toml(2, true);
    REQUIRE(error_of(scene(good)).empty());
    const auto replaced = [&](const std::string& from, const std::string& to) {
        std::string t = good;
        const auto at = t.find(from);
        REQUIRE(at != std::string::npos);
        return t.replace(at, from.size(), to);
    };
    SECTION("negative pre-exponential factor") {
        const auto e = error_of(
            scene(replaced("pre_exponential_per_s = 2.8", "pre_exponential_per_s = -2.8")));
        CHECK_THAT(e, Catch::Contains("chemistry.primary.pre_exponential_per_s = -2.8"));
        CHECK_THAT(e, Catch::Contains("(0, inf)"));
    }
    SECTION("shrinkage values outside [0, 1]") {
        const auto e =
            error_of(scene(replaced("pattern = 2", "alpha = 1.5\nbeta = 0.0\ngamma = 0.3\n"
                                                   "solid_fraction = 0.5\npore_fraction = 0.5")));
        CHECK_THAT(e, Catch::Contains("chemistry.shrinkage.alpha = 1.5"));
        CHECK_THAT(e, Catch::Contains("[0, 1]"));
    }
    SECTION("explicit shrinkage values are used") {
        std::string t = scene(replaced("pattern = 2", "alpha = 0.3\nbeta = 0.0\ngamma = 0.3\n"
                                                      "solid_fraction = 0.5\npore_fraction = 0.5"));
        const auto c = simulation::parse_case(t, "ok.toml", {});
        CHECK(c.chemistry.shrinkage_preset == 0);
        CHECK(c.chemistry.shrinkage.alpha == 0.3);
        CHECK(c.chemistry.shrinkage.solid_fraction == 0.5);
    }
    SECTION("solid and pore fractions that do not sum to 1") {
        const auto e =
            error_of(scene(replaced("pattern = 2", "alpha = 0.3\nbeta = 0.0\ngamma = 0.3\n"
                                                   "solid_fraction = 0.5\npore_fraction = 0.6")));
        CHECK_THAT(e, Catch::Contains("must sum to 1"));
    }
    SECTION("a preset and explicit values together") {
        const auto e = error_of(scene(replaced("pattern = 2", "pattern = 2\nalpha = 0.3")));
        CHECK_THAT(e, Catch::Contains("choose the preset or the five values"));
    }
    SECTION("a pattern outside 1..4") {
        const auto e = error_of(scene(replaced("pattern = 2", "pattern = 5")));
        CHECK_THAT(e, Catch::Contains("chemistry.shrinkage.pattern = 5"));
    }
    SECTION("no shrinkage given") {
        const auto e = error_of(scene(replaced("[chemistry.shrinkage]\npattern = 2\n", "")));
        CHECK_THAT(e, Catch::Contains("missing [chemistry.shrinkage]"));
    }
    SECTION("a reactive material that is not a material") {
        const auto e = error_of(
            scene(replaced("reactive_material = \"grain\"", "reactive_material = \"grian\"")));
        CHECK_THAT(e, Catch::Contains("chemistry.reactive_material = \"grian\" is not a material"));
        CHECK_THAT(e, Catch::Contains("did you mean 'grain'"));
    }
    SECTION("chemistry without heat") {
        const auto e = error_of(scene(good, false));
        CHECK_THAT(e, Catch::Contains("needs heat.model = \"particles\""));
    }
    SECTION("a missing char heat capacity") {
        const auto e = error_of(scene(replaced("char_heat_capacity_j_kg_k = 1100.0\n", "")));
        CHECK_THAT(e, Catch::Contains("chemistry.char_heat_capacity_j_kg_k"));
        CHECK_THAT(e, Catch::Contains("J/(kg K)"));
        CHECK_THAT(e, Catch::Contains("(0, inf)"));
    }
    SECTION("a char heat capacity out of range") {
        const auto e = error_of(scene(
            replaced("char_heat_capacity_j_kg_k = 1100.0", "char_heat_capacity_j_kg_k = 0.0")));
        CHECK_THAT(e, Catch::Contains("chemistry.char_heat_capacity_j_kg_k = 0"));
        CHECK_THAT(e, Catch::Contains("(0, inf)"));
    }
    SECTION("a missing rate constant") {
        const auto e = error_of(scene(replaced("activation_energy_j_mol = 196500.0\n", "")));
        CHECK_THAT(e, Catch::Contains("chemistry.tar.activation_energy_j_mol"));
    }
    SECTION("reaction tables without the model") {
        const std::string tables = good.substr(good.find("[chemistry.primary]"));
        const auto e = error_of(scene("[chemistry]\nmodel = \"none\"\n" + tables));
        CHECK_THAT(e, Catch::Contains("[chemistry.primary] has no effect"));
    }
}
