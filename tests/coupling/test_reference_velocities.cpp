// Reference solutions (PHYSICS.md §5): Schiller-Naumann terminal velocities and Ergun U_mf.
// PHYSICS.md gives them to 3-4 digits; the tolerance 0.5 % covers that rounding (the solver
// itself is exact to machine precision: checked against the force balance).
#include "base/error.hpp"
#include "coupling/drag_models.hpp"
#include "coupling/reference_velocities.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <iostream>

using namespace pyrobed;
using namespace pyrobed::coupling;

namespace {
// N2 at 773 K and 1 atm: ρ = p M/(R T), μ = 3.58e-5 Pa s (PHYSICS.md §2)
const double rho_n2_773 = ideal_gas_density(101325.0, 28.013, 773.0);
const double rho_n2_300 = ideal_gas_density(101325.0, 28.013, 300.0);
} // namespace

TEST_CASE("N2 density", "[unit][verification]") {
    CHECK(rho_n2_773 == Approx(0.44165).epsilon(1e-4));
    CHECK(rho_n2_300 == Approx(1.13799).epsilon(1e-4));
    CHECK_THROWS_AS(ideal_gas_density(101325.0, 28.013, 0.0), InputError);
}

TEST_CASE("Schiller-Naumann terminal velocities (PHYSICS.md §5)", "[unit][verification]") {
    struct Case {
        const char* name;
        double d, rho_p, expected;
    };
    const Case cases[] = {{"sand 520 um", 520e-6, 2649.0, 4.39},
                          {"sand 50 um", 50e-6, 2649.0, 0.0986},
                          {"cellulose 0.4 mm", 0.4e-3, 600.0, 1.006},
                          {"pattern-4 char d = 0.284 d0", 0.284 * 0.4e-3, 600.0, 0.113}};
    // pattern-4 char: PHYSICS.md's "0.114 mm" is 0.284 x 0.4 mm = 0.1136 mm rounded; 0.113 m/s
    // is the velocity at 0.1136 mm (at 0.114 mm exactly it is 0.1138 m/s)
    for (const Case& c : cases) {
        const SettlingInput in{.d_p = c.d, .rho_p = c.rho_p, .rho_f = rho_n2_773, .mu_f = 3.58e-5};
        const double u = terminal_velocity(in);
        std::cout << "terminal velocity " << c.name << ": " << u << " m/s (PHYSICS.md "
                  << c.expected << ")\n";
        CHECK(u == Approx(c.expected).epsilon(0.005));
        // the force balance holds at the root: weight - buoyancy = ½ ρ_f C_D A U²
        const double re = rho_n2_773 * c.d * u / 3.58e-5;
        const double weight = (c.rho_p - rho_n2_773) * 9.81 * std::acos(-1.0) * c.d * c.d * c.d / 6;
        const double drag =
            0.5 * rho_n2_773 * schiller_naumann_cd(re) * std::acos(-1.0) * c.d * c.d / 4 * u * u;
        CHECK(drag == Approx(weight).epsilon(1e-12));
    }
    const SettlingInput fine{.d_p = 50e-6, .rho_p = 2649.0, .rho_f = rho_n2_773, .mu_f = 3.58e-5};
    const double stokes = stokes_terminal_velocity(fine);
    std::cout << "Stokes 50 um: " << stokes << " m/s (PHYSICS.md 0.1008)\n";
    CHECK(stokes == Approx(0.1008).epsilon(0.001));
    CHECK(terminal_velocity(fine) < stokes);
    // the Re = 1000 gap: a balance between C_D Re² = 438,288 and 440,000 returns Re = 1000
    SettlingInput gap = fine;
    gap.d_p = 1e-3;
    gap.g = 1.0;
    const double ar =
        gap.rho_f * (gap.rho_p - gap.rho_f) * gap.d_p * gap.d_p * gap.d_p / (gap.mu_f * gap.mu_f);
    gap.g = 439000.0 / (4.0 / 3.0 * ar);
    const double u = terminal_velocity(gap);
    CHECK(gap.rho_f * gap.d_p * u / gap.mu_f == Approx(1000.0).epsilon(1e-12));
}

TEST_CASE("Ergun minimum fluidization velocity (PHYSICS.md §5)", "[unit][verification]") {
    // 520 µm sand, ε_mf = 0.40, sphericity 1
    const ErgunInput cold{.d_p = 520e-6, .rho_p = 2649.0, .rho_f = rho_n2_300, .mu_f = 1.79e-5};
    const ErgunInput hot{.d_p = 520e-6, .rho_p = 2649.0, .rho_f = rho_n2_773, .mu_f = 3.58e-5};
    const double u300 = ergun_minimum_fluidization_velocity(cold);
    const double u773 = ergun_minimum_fluidization_velocity(hot);
    std::cout << "U_mf 300 K: " << u300 << " m/s (PHYSICS.md 0.242), 773 K: " << u773
              << " m/s (0.137)\n";
    CHECK(u300 == Approx(0.242).epsilon(0.005));
    CHECK(u773 == Approx(0.137).epsilon(0.005));
    // at U_mf the Ergun gradient equals the bed weight per volume
    CHECK(ergun_pressure_gradient(hot, 0.4, u773) ==
          Approx(0.6 * (2649.0 - rho_n2_773) * 9.81).epsilon(1e-13));
}

TEST_CASE("reference solutions reject non-physical input", "[unit][verification]") {
    SettlingInput in{.d_p = 0.0, .rho_p = 2649.0, .rho_f = 0.44, .mu_f = 3.58e-5};
    CHECK_THROWS_WITH(terminal_velocity(in),
                      "particle diameter must be a positive finite number, got 0 m");
    in.d_p = -1e-3;
    CHECK_THROWS_AS(stokes_terminal_velocity(in), InputError);
    in.d_p = 1e-3;
    in.rho_p = 0.3;
    CHECK_THROWS_WITH(terminal_velocity(in), Catch::Contains("must exceed the gas density"));
    ErgunInput bed{.d_p = 520e-6, .rho_p = 2649.0, .rho_f = 0.44, .mu_f = 3.58e-5, .eps_mf = 1.2};
    CHECK_THROWS_WITH(ergun_minimum_fluidization_velocity(bed),
                      Catch::Contains("eps_mf must be in (0, 1)"));
    bed.eps_mf = 0.4;
    bed.mu_f = 0.0;
    CHECK_THROWS_AS(ergun_minimum_fluidization_velocity(bed), InputError);
}
