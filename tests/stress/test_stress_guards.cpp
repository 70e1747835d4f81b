// The guards added for the stability stress sweeps (docs/stability.md): the per-step overlap
// alarm (stops at the first step past stability.overlap_error, on every rank, whatever the
// guards' cadence), the overlap message (the pair, its materials and a stiffness that passes),
// the t_c/dt diagnosis in the backstop guards' messages when the collision-time guard is off,
// and the gas guards (the cell, the convective number, the gas.dt_s that passes).
#include "support/scene.hpp"

#include "base/error.hpp"
#include "fluid/gas_guard.hpp"
#include "simulation/simulation.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

using namespace pyrobed;
using Catch::Matchers::Contains;
using pyrobed::testing::Scene;

namespace {

/// Two 1 mm grains (2500 kg/m³) 0.1 mm apart, closing at 1 m/s, on a soft spring (k_n = 1 N/m:
/// t_c = π sqrt(m_eff/k_n) = 2.5 ms = 254 steps of 10 µs, so the collision-time guard is
/// content): the undamped peak overlap v sqrt(m_eff/k_n) = 0.81 mm is 81 % of d, so the
/// contact passes overlap_error = 25 % after a few tens of steps. The pair straddles x = 5 mm,
/// where 2 and 4 ranks cut the domain.
Scene soft_pair(const std::string& stability) {
    Scene s;
    s.pair.kn = 1.0;
    s.dt = 1e-5;
    s.steps = 1000;
    const double c1[3] = {0.00445, 0.005, 0.005}, c2[3] = {0.00555, 0.005, 0.005};
    const double v1[3] = {0.5, 0, 0}, v2[3] = {-0.5, 0, 0};
    s.inserts = testing::one_particle(c1, 1e-3, v1) + testing::one_particle(c2, 1e-3, v2);
    // the guards' own cadence never comes within the run: only the alarm can stop it
    s.extra = "[stability]\ncheck_every = 1000000\n" + stability;
    return s;
}

bool owned_state_finite(const simulation::Simulation& sim) {
    const auto& p = sim.particles();
    bool ok = true;
    for (std::size_t i = 0; i < p.n_owned(); ++i)
        for (int d = 0; d < 3; ++d) ok = ok && std::isfinite(p.x[i][d]) && std::isfinite(p.v[i][d]);
    return ok;
}

} // namespace

TEST_CASE("the overlap alarm stops every rank at the first step past overlap_error", "[mpi]") {
    // reference: the same collision with overlap_error out of reach; the step whose force loop
    // first measures more than 25 % (thermo's largest overlap is that of the last force loop)
    std::int64_t first = -1;
    {
        simulation::Simulation ref(testing::make_case(soft_pair("overlap_error = 0.99\n")),
                                   MPI_COMM_WORLD);
        ref.setup();
        for (int n = 0; n < 200 && first < 0; ++n) {
            ref.step();
            if (ref.thermo().max_overlap_ratio > 0.25) first = ref.step_count();
        }
    }
    REQUIRE(first > 10); // the contact starts after 10 steps: the overlap did grow past 25 %
    simulation::Simulation sim(testing::make_case(soft_pair("")), MPI_COMM_WORLD);
    sim.setup();
    std::string message;
    try {
        for (int n = 0; n < 200; ++n) sim.step();
    } catch (const NumericalError& e) {
        message = e.what();
    }
    REQUIRE_FALSE(message.empty()); // stopped on this rank (every rank: the alarm is agreed)
    INFO(message);
    CHECK(sim.step_count() == first); // stopped before the forces of the next step
    CHECK_THAT(message, Contains("at step " + std::to_string(first) + " ") &&
                            Contains("(grain) with particle") &&
                            Contains("above stability.overlap_error = 25 %") &&
                            Contains("raise stiffness_n_m of the grain-grain pair from 1 N/m"));
    CHECK(owned_state_finite(sim));
}

TEST_CASE("with the collision-time guard off, the backstops name the under-resolved pair",
          "[unit]") {
    // t_c/dt = 3 with allow_low_tc_ratio: the set-up passes; a particle then leaves through the
    // floor (as an unstable contact would send it) and the escape message names the cause
    Scene s;
    s.hi[0] = s.hi[1] = s.hi[2] = 0.01;
    const double c1[3] = {0.004, 0.005, 0.005}, c2[3] = {0.0051, 0.005, 0.005}, v0[3] = {0, 0, 0};
    s.inserts = testing::one_particle(c1, 1e-3, v0) + testing::one_particle(c2, 1e-3, v0);
    const double m_eff = 0.5 * 2500 * M_PI / 6 * 1e-9;
    const double tc = std::sqrt(m_eff * (M_PI * M_PI + std::pow(std::log(0.95), 2)) / 1600);
    for (const bool low : {true, false}) {
        s.dt = low ? tc / 3 : 1e-6;
        s.extra = "[stability]\nallow_low_tc_ratio = true\n";
        simulation::Simulation sim(testing::make_case(s), MPI_COMM_SELF);
        sim.setup();
        sim.particles().x[0].z = -2e-3;
        std::string message;
        try {
            sim.check_health();
        } catch (const NumericalError& e) {
            message = e.what();
        }
        INFO(message);
        REQUIRE_THAT(message, Contains("escaped through the z low wall"));
        if (low)
            CHECK_THAT(message, Contains("under-resolved: t_c/dt = 3 for grain-grain contacts") &&
                                    Contains("(stability.allow_low_tc_ratio = true)") &&
                                    Contains("set stability.min_tc_steps = 10"));
        else // t_c/dt = 24.5 at 1 µs: above tc_ratio_warn = 20, no t_c diagnosis
            CHECK_THAT(message, !Contains("under-resolved"));
    }
}

TEST_CASE("the gas velocity guard names the cell, its convective number and a dt that passes",
          "[unit]") {
    // a closed 6 x 6 x 6 mm box of 1 mm cells with gas at rest and one grain; one face velocity
    // set to 200 m/s: Σ_d |u_d| Δt/Δx_d = 200 × 1e-5 / 1e-3 = 2 in the two cells sharing the
    // face, above 1; the remedy is the Δt of convective number 0.5 there, 0.5 × 1e-3/200 s
    Scene s;
    s.hi[0] = s.hi[1] = s.hi[2] = 0.006;
    const double c[3] = {0.003, 0.003, 0.001}, v0[3] = {0, 0, 0};
    s.inserts = testing::one_particle(c, 5e-4, v0);
    s.extra = "[gas]\nmodel = \"isothermal\"\ncells = [6, 6, 6]\ndt_s = 1e-5\n"
              "viscosity_pa_s = 3.58e-5\nmolar_mass_kg_kmol = 28.013\ntemperature_k = 773.0\n"
              "pressure_pa = 101325.0\ndrag = \"gidaspow\"\n"
              "x_lo = \"no_slip\"\nx_hi = \"no_slip\"\ny_lo = \"no_slip\"\ny_hi = \"no_slip\"\n"
              "z_lo = \"no_slip\"\nz_hi = \"no_slip\"\n";
    simulation::Simulation sim(testing::make_case(s), MPI_COMM_SELF);
    sim.setup();
    auto* gas = sim.gas();
    REQUIRE(gas != nullptr);
    const auto& layout = gas->layout();
    auto& state = gas->state();
    CHECK(fluid::check_gas_velocity(layout, state, 1e-5, 1.0, " at step 0").empty());
    state.u[2](2, 3, 4) = -200.0; // the face between cells (2, 3, 3) and (2, 3, 4)
    const std::string message = fluid::check_gas_velocity(layout, state, 1e-5, 1.0, " at step 7");
    INFO(message);
    CHECK_THAT(message, Contains("gas velocity 200 m/s in cell (2, 3, 3)") ||
                            Contains("gas velocity 200 m/s in cell (2, 3, 4)"));
    CHECK_THAT(message, Contains("at step 7") && Contains("convective number") &&
                            Contains("= 2 with gas.dt_s = 1e-05 s") &&
                            Contains("reduce gas.dt_s to at most 2.5e-06 s"));
    state.u[2](2, 3, 4) = std::numeric_limits<double>::quiet_NaN(); // non-finite stops too
    CHECK_THAT(fluid::check_gas_velocity(layout, state, 1e-5, 1.0, ""),
               Contains("non-finite gas velocity in cell (2, 3, 3)") ||
                   Contains("non-finite gas velocity in cell (2, 3, 4)"));
    // the isothermal model has no temperature to check
    CHECK(fluid::check_gas_thermo(layout, state, 1e-5, "").empty());
}
