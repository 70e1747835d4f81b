// Drag laws (PHYSICS.md §3.2): hand-computed values, the Gidaspow switch, the C_D branch, the
// dilute and Stokes limits, the frozen-bed Ergun balance, the registry and bad input.
#include "base/error.hpp"
#include "coupling/deposition.hpp"
#include "coupling/drag_models.hpp"
#include "coupling/reference_velocities.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

using namespace pyrobed;
using namespace pyrobed::coupling;

namespace {
// air-like gas, a 0.5 mm particle, slip 0.5 m/s: Re = ε_f 1.2 · 5e-4 · 0.5 / 1.8e-5 = 16.667 ε_f
DragInput input(double eps_f) {
    return {.eps_f = eps_f, .rho_f = 1.2, .mu_f = 1.8e-5, .d_p = 5e-4, .slip = 0.5};
}
} // namespace

TEST_CASE("drag laws against hand-computed values", "[unit][drag]") {
    // Ergun, ε_f = 0.45: β = 150 ε_s² μ/(ε_f d²) + 1.75 ε_s ρ |s|/d
    //   = 150 · 0.3025 · 1.8e-5 / (0.45 · 2.5e-7) + 1.75 · 0.55 · 1.2 · 0.5 / 5e-4
    //   = 7260.00 + 1155.00 = 8415.00 kg/m³/s
    CHECK((1 - 0.45) * ergun_beta_over_eps_s(input(0.45)) == Approx(8415.00).epsilon(1e-6));
    // Ergun, ε_f = 0.9: 150 · 0.01 · 1.8e-5/(0.9 · 2.5e-7) + 1.75 · 0.1 · 1.2 · 0.5/5e-4
    //   = 120.000 + 210.000 = 330.000
    CHECK((1 - 0.9) * ergun_beta_over_eps_s(input(0.9)) == Approx(330.000).epsilon(1e-6));
    // Wen-Yu, ε_f = 0.9: Re = 15, 15^0.687 = 6.42650, C_D = 24/15 (1 + 0.15 · 6.42650) = 3.14236,
    //   0.9^-2.65 = 1.32208; β = ¾ C_D ε_s ε_f ρ |s| ε_f^-2.65 / d
    //   = 0.75 · 3.14236 · 0.1 · 0.9 · 1.2 · 0.5 · 1.32208 / 5e-4 = 336.510
    CHECK(particle_reynolds(input(0.9)) == Approx(15.0).epsilon(1e-14));
    CHECK(schiller_naumann_cd(15.0) == Approx(3.14236).epsilon(2e-6));
    CHECK((1 - 0.9) * wen_yu_beta_over_eps_s(input(0.9)) == Approx(336.510).epsilon(2e-6));
    // Gidaspow: Ergun at 0.45, Wen-Yu at 0.9
    const DragLaw gid = drag_law_from_name("gidaspow");
    CHECK(evaluate_drag(gid, input(0.45), 1.0).beta == Approx(8415.00).epsilon(1e-6));
    CHECK(evaluate_drag(gid, input(0.9), 1.0).beta == Approx(336.510).epsilon(2e-6));
    // the particle coefficient K = V_p β/ε_s: f_d = K (u_f - v)
    const double vp = sphere_volume(2.5e-4);
    const DragCoefficients c = evaluate_drag(gid, input(0.9), vp);
    CHECK(c.particle_coefficient == Approx(vp * 336.510 / 0.1).epsilon(2e-6));
    const Vec3 f = drag_force(c.particle_coefficient, {0, 0, 0.5}, {0, 0, 0});
    CHECK(f.z == Approx(vp * 3365.10 * 0.5).epsilon(2e-6));
    CHECK(f.x == 0.0);
}

TEST_CASE("Gidaspow switches at ε_f = 0.8 without blending", "[unit][drag]") {
    const DragInput at = input(0.8);
    const DragInput above = input(std::nextafter(0.8, 1.0));
    CHECK(gidaspow_beta_over_eps_s(at) == ergun_beta_over_eps_s(at));
    CHECK(gidaspow_beta_over_eps_s(above) == wen_yu_beta_over_eps_s(above));
    // the jump is kept (no blending): here Ergun 4800.00 vs Wen-Yu 4422.41 (β/ε_s at 0.8)
    CHECK(ergun_beta_over_eps_s(at) == Approx(4800.00).epsilon(1e-6));
    CHECK(wen_yu_beta_over_eps_s(at) == Approx(4422.41).epsilon(2e-6));
    CHECK(gidaspow_beta_over_eps_s(at) - gidaspow_beta_over_eps_s(above) ==
          Approx(4800.00 - 4422.41).epsilon(1e-4));
}

TEST_CASE("Wen-Yu C_D branch at Re = 1000", "[unit][drag]") {
    // below: 24/Re (1 + 0.15 Re^0.687) -> 0.438288 as Re -> 1000; at and above: 0.44
    CHECK(schiller_naumann_cd(1000.0) == 0.44);
    CHECK(schiller_naumann_cd(std::nextafter(1000.0, 0.0)) == Approx(0.438288).epsilon(1e-6));
    CHECK(schiller_naumann_cd(5000.0) == 0.44);
    CHECK(schiller_naumann_cd_re(1000.0) == Approx(440.0).epsilon(1e-15));
    // through the law: slip 33.3333 m/s gives Re = 1000 at ε_f = 0.9
    DragInput in = input(0.9);
    in.slip = 1000.0 * in.mu_f / (in.eps_f * in.rho_f * in.d_p);
    const double re = particle_reynolds(in);
    INFO("Re = " << re);
    const double cd = re < 1000.0 ? schiller_naumann_cd(re) : 0.44;
    CHECK(wen_yu_beta_over_eps_s(in) ==
          Approx(0.75 * cd * in.eps_f * in.rho_f * in.slip * std::pow(in.eps_f, -2.65) / in.d_p)
              .epsilon(1e-13));
}

TEST_CASE("drag limits: isolated particle, zero slip, continuity", "[unit][drag]") {
    const double d = 5e-4, rho = 1.2, mu = 1.8e-5;
    const double vp = std::numbers::pi * d * d * d / 6.0;
    // ε_f = 1: β = 0 for the gas, K finite and equal to the single-sphere drag
    // ½ ρ C_D (π d²/4) |s| (per unit slip)
    for (double slip : {0.01, 0.5, 3.0, 50.0}) {
        DragInput in{1.0, rho, mu, d, slip};
        const DragCoefficients c = evaluate_drag(WenYuDrag{}, in, vp);
        CHECK(c.beta == 0.0);
        const double re = rho * d * slip / mu;
        const double single =
            0.5 * rho * schiller_naumann_cd(re) * std::numbers::pi * d * d / 4.0 * slip;
        CHECK(c.particle_coefficient == Approx(single).epsilon(1e-13));
        CHECK(std::isfinite(evaluate_drag(GidaspowDrag{}, in, vp).particle_coefficient));
    }
    // zero slip: the Stokes limit K = 3π μ d ε_f^-2.65, no division by Re
    DragInput still{1.0, rho, mu, d, 0.0};
    CHECK(evaluate_drag(WenYuDrag{}, still, vp).particle_coefficient ==
          Approx(3.0 * std::numbers::pi * mu * d).epsilon(1e-14));
    still.eps_f = 0.7;
    CHECK(evaluate_drag(ErgunDrag{}, still, vp).particle_coefficient ==
          Approx(vp * 150.0 * 0.3 * mu / (0.7 * d * d)).epsilon(1e-13));
    // each law is continuous in ε_f and slip away from its switches
    for (const DragLawEntry& e : drag_laws()) {
        for (double eps : {0.41, 0.6, 0.79, 0.81, 0.95, 0.999}) {
            DragInput a = input(eps), b = input(eps * (1 + 1e-9));
            const double ka = evaluate_drag(e.law, a, vp).particle_coefficient;
            const double kb = evaluate_drag(e.law, b, vp).particle_coefficient;
            CHECK(std::abs(kb - ka) <= 1e-7 * ka);
        }
    }
}

TEST_CASE("frozen bed: β U balances the Ergun pressure gradient", "[unit][drag]") {
    // fixed particles, superficial velocity U, interstitial u_f = U/ε; model A gas momentum in
    // steady state: 0 = -ε dp/dz - β u_f, so -dp/dz = β U / ε², which must equal Ergun's
    // 150 μ U (1-ε)²/(ε³ d²) + 1.75 ρ U² (1-ε)/(ε³ d)
    const ErgunInput bed{.d_p = 520e-6, .rho_p = 2649, .rho_f = 0.4417, .mu_f = 3.58e-5};
    double worst = 0.0;
    for (double eps : {0.36, 0.40, 0.45, 0.55, 0.7, 0.8}) {
        for (double u : {0.01, 0.137, 0.36, 1.5}) {
            const DragInput in{eps, bed.rho_f, bed.mu_f, bed.d_p, u / eps};
            const double beta = evaluate_drag(GidaspowDrag{}, in, 1.0).beta;
            const double gradient = beta * u / (eps * eps);
            const double ergun = ergun_pressure_gradient(bed, eps, u);
            worst = std::max(worst, std::abs(gradient - ergun) / ergun);
        }
    }
    INFO("worst relative difference " << worst);
    CHECK(worst <= 1e-12);
}

TEST_CASE("drag law registry by name", "[unit][drag]") {
    REQUIRE(drag_laws().size() == 3);
    for (const DragLawEntry& e : drag_laws()) {
        CHECK(drag_law_name(drag_law_from_name(e.name)) == e.name);
        CHECK_FALSE(e.description.empty());
    }
    CHECK(std::holds_alternative<WenYuDrag>(drag_law_from_name("wen_yu")));
    CHECK(std::holds_alternative<ErgunDrag>(drag_law_from_name("ergun")));
    CHECK(std::holds_alternative<GidaspowDrag>(drag_law_from_name("gidaspow")));
    CHECK_THROWS_AS(drag_law_from_name("Gidaspow"), InputError);
    CHECK_THROWS_WITH(drag_law_from_name("syamlal"),
                      "unknown drag law 'syamlal'; valid names: 'wen_yu', 'ergun', 'gidaspow'");
}

TEST_CASE("drag: non-physical input is a numerical error with the values", "[unit][drag]") {
    CHECK_THROWS_AS(check_drag_input(input(0.0)), NumericalError);
    CHECK_THROWS_AS(check_drag_input(input(-0.2)), NumericalError);
    CHECK_THROWS_AS(check_drag_input(input(1.1)), NumericalError);
    CHECK_THROWS_AS(check_drag_input(input(std::nan(""))), NumericalError);
    CHECK_THROWS_WITH(check_drag_input(input(-0.2)), Catch::Contains("eps_f must be in (0, 1]") &&
                                                         Catch::Contains("overfill") &&
                                                         Catch::Contains("eps_f = -0.2"));
    DragInput bad = input(0.5);
    bad.d_p = 0.0;
    CHECK_THROWS_WITH(evaluate_drag(GidaspowDrag{}, bad, 1.0),
                      Catch::Contains("particle diameter must be positive") &&
                          Catch::Contains("d_p = 0 m"));
    bad = input(0.5);
    bad.mu_f = -1.0;
    CHECK_THROWS_AS(evaluate_drag(ErgunDrag{}, bad, 1.0), NumericalError);
    bad = input(0.5);
    bad.slip = -1.0;
    CHECK_THROWS_AS(evaluate_drag(ErgunDrag{}, bad, 1.0), NumericalError);
    CHECK_NOTHROW(check_drag_input(input(1.0)));

    // the particle loop names the particle
    std::vector<DragInput> in{input(0.5), input(0.9), input(0.0)};
    std::vector<double> vol(3, 1e-10), k(3, 0.0);
    CHECK_THROWS_WITH(particle_drag_coefficients(GidaspowDrag{}, in, vol, k),
                      Catch::Contains("local particle 2"));
    in[2] = input(0.95);
    particle_drag_coefficients(GidaspowDrag{}, in, vol, k);
    for (std::size_t i = 0; i < 3; ++i)
        CHECK(k[i] == evaluate_drag(GidaspowDrag{}, in[i], 1e-10).particle_coefficient);
}

TEST_CASE("pressure-gradient force -V_p ∇p", "[unit][drag]") {
    const Vec3 f = pressure_gradient_force(2e-10, {0.0, 0.0, -15600.0});
    CHECK(f.z == Approx(2e-10 * 15600.0).epsilon(1e-15));
    CHECK(f.x == 0.0);
}

TEST_CASE("frozen drag coefficients give every law's K = V β/ε_s", "[unit][drag]") {
    // The DEM sub-steps evaluate K from the coefficients frozen for the fluid step (FrozenDrag):
    // the same K as the law's β/ε_s to round-off, for every law, across the Gidaspow switch,
    // across the Schiller-Naumann branch at Re = 1000 and at zero slip. Each form is a few
    // products of the same factors (and one pow), so 1e-14 relative bounds the rounding.
    const double vol = sphere_volume(2.6e-4);
    for (const DragLawEntry& e : drag_laws()) {
        double worst = 0.0;
        int wen_yu_forms = 0, ergun_forms = 0;
        for (double eps : {0.36, 0.45, 0.62, 0.8, 0.8000001, 0.9, 0.999, 1.0})
            for (double slip : {0.0, 1e-6, 0.01, 0.36, 2.0, 50.0, 1e3 * 3.58e-5 / 0.46 / 5.2e-4}) {
                const DragInput in{eps, 0.44, 3.58e-5, 5.2e-4, slip};
                const FrozenDrag f = freeze_drag(e.law, in, vol);
                (f.c > 0.0 ? wen_yu_forms : ergun_forms) += 1;
                const double k = frozen_k(f, slip);
                const double ref = evaluate_drag(e.law, in, vol).particle_coefficient;
                if (ref == 0.0) { // Ergun at ε_f = 1 and no slip: no drag at all
                    CHECK(k == 0.0);
                    continue;
                }
                worst = std::max(worst, std::abs(k - ref) / ref);
            }
        INFO(e.name << ": worst relative difference " << worst);
        CHECK(worst <= 1e-14);
        // the form follows the law (Gidaspow by ε_f: 4 of the 8 fractions are above 0.8)
        CHECK(wen_yu_forms == (e.name == "ergun" ? 0 : e.name == "wen_yu" ? 56 : 28));
        CHECK(ergun_forms == 56 - wen_yu_forms);
    }
    // the Wen-Yu high-Re branch: K linear in the slip beyond Re = 1000
    const DragInput fast{1.0, 0.44, 3.58e-5, 5.2e-4, 500.0};
    const FrozenDrag f = freeze_drag(WenYuDrag{}, fast, vol);
    REQUIRE(f.c * fast.slip > 1000.0);
    CHECK(frozen_k(f, fast.slip) ==
          Approx(evaluate_drag(WenYuDrag{}, fast, vol).particle_coefficient).epsilon(1e-14));
}
