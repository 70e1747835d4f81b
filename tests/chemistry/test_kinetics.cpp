// Pyrolysis kinetics (engine/chemistry/kinetics.hpp): the exact step against the isothermal
// closed form of PHYSICS.md §5, against long-double references, mass conservation, the k1 ≈ K
// branch, the reaction heat and bad input.
#include "base/error.hpp"
#include "chemistry/kinetics.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace pyrobed;
using namespace pyrobed::chemistry;

namespace {

struct Products {
    Masses masses;
    double tar = 0.0;
    double gas = 0.0;
    double heat = 0.0;
};

// n equal steps of dt at constant T, products summed.
Products run(Masses m, double temperature_k, double dt_s, int n, const KineticParams& p) {
    Products out;
    for (int i = 0; i < n; ++i) {
        const StepResult r = integrate(m, temperature_k, dt_s, p);
        m = r.masses;
        out.tar += r.tar_released;
        out.gas += r.gas_released;
        out.heat += r.reaction_heat_j;
    }
    out.masses = m;
    return out;
}

// Independent reference: the textbook closed form (PHYSICS.md §5) in long double from M_c = 1,
// M_a = M_char = 0, with the products from the final masses (tar : gas+char = k2 : k3).
struct Reference {
    long double active, tar, gas, char_mass;
};
Reference textbook(const Rates& k, double t, double y) {
    const long double k1 = k.k1, k2 = k.k2, k3 = k.k3, kk = k2 + k3, tl = t;
    const long double cellulose = std::exp(-k1 * tl);
    const long double active = k1 / (kk - k1) * (std::exp(-k1 * tl) - std::exp(-kk * tl));
    const long double converted = 1.0L - cellulose - active;
    return Reference{.active = active,
                     .tar = converted * k2 / kk,
                     .gas = converted * k3 / kk * (1.0L - y),
                     .char_mass = converted * k3 / kk * y};
}

} // namespace

TEST_CASE("isothermal pyrolysis matches the closed form of PHYSICS.md §5",
          "[verification][chemistry]") {
    const KineticParams p = hu2019_kinetics();
    struct Case {
        double temperature_k, time_s, active, tar, gas, char_mass;
    };
    // t -> ∞ as 1000 s: e^{-K t} with K = 18.1 1/s is 0 in double.
    const std::vector<Case> cases{{773.0, 0.10, 0.1656, 0.7940, 0.0263, 0.0141},
                                  {773.0, 1000.0, 0.0, 0.9516, 0.0315, 0.0169},
                                  {723.0, 1.0, 0.1074, 0.8238, 0.0447, 0.0241}};
    int checked = 0;
    for (const Case& c : cases) {
        CAPTURE(c.temperature_k, c.time_s);
        const Products one = run({1.0, 0.0, 0.0}, c.temperature_k, c.time_s, 1, p);
        const Products many = run({1.0, 0.0, 0.0}, c.temperature_k, c.time_s / 1000.0, 1000, p);
        // The table is rounded to 4 decimals, so the exact values lie within half a unit of the
        // last digit: 5e-5 absolute.
        const double table_tol = 5e-5;
        CHECK(std::abs(one.masses.active - c.active) <= table_tol);
        CHECK(std::abs(one.tar - c.tar) <= table_tol);
        CHECK(std::abs(one.gas - c.gas) <= table_tol);
        CHECK(std::abs(one.masses.char_mass - c.char_mass) <= table_tol);
        // Against the textbook formula in long double: a few double roundings (1e-16 each) in
        // the kernel, and the long-double formula's cancellation 1 - M_c - M_a (1e-19): 1e-13.
        const Reference ref = textbook(rates(c.temperature_k, p), c.time_s, p.char_yield);
        CHECK(std::abs(one.masses.active - static_cast<double>(ref.active)) <= 1e-13);
        CHECK(std::abs(one.tar - static_cast<double>(ref.tar)) <= 1e-13);
        CHECK(std::abs(one.gas - static_cast<double>(ref.gas)) <= 1e-13);
        CHECK(std::abs(one.masses.char_mass - static_cast<double>(ref.char_mass)) <= 1e-13);
        // Exactness: the exact flow composed 1000 times equals one step; the difference is
        // rounding accumulated over 1000 steps (1000 × ~1e-16 = 1e-13), so 1e-12.
        CHECK(std::abs(many.masses.cellulose - one.masses.cellulose) <= 1e-12);
        CHECK(std::abs(many.masses.active - one.masses.active) <= 1e-12);
        CHECK(std::abs(many.masses.char_mass - one.masses.char_mass) <= 1e-12);
        CHECK(std::abs(many.tar - one.tar) <= 1e-12);
        CHECK(std::abs(many.gas - one.gas) <= 1e-12);
        CHECK(std::abs(many.heat - one.heat) <= 1e-12 * 255e3); // J per kg of cellulose
        ++checked;
    }
    REQUIRE(checked == 3);
}

TEST_CASE("the rates are the Arrhenius law of the PHYSICS.md table", "[unit][chemistry]") {
    const Rates k = rates(773.0, hu2019_kinetics());
    // k1 ≈ 1.2e3 1/s at 773 K (PHYSICS.md §3.5); the values to 1e-12 relative are A e^{-E/RT}
    // computed independently in Python (math.exp).
    CHECK(k.k1 == Approx(1165.8650313809785).epsilon(1e-12));
    CHECK(k.k2 == Approx(17.26310968714087).epsilon(1e-12));
    CHECK(k.k3 == Approx(0.878417776189124).epsilon(1e-12));
    CHECK(arrhenius_rate(hu2019_tar_cracking(), 773.0) ==
          Approx(4.28e6 * std::exp(-108e3 / (8.314 * 773.0))).epsilon(1e-15));
}

TEST_CASE("a step conserves mass to round-off and keeps masses non-negative", "[unit][chemistry]") {
    const KineticParams p = hu2019_kinetics();
    const std::vector<Masses> starts{
        {1.0, 0.0, 0.0}, {0.6, 0.3, 0.1}, {0.0, 1.0, 0.0}, {1e-12, 3e-13, 2e-14}};
    double worst = 0.0;
    int checked = 0;
    for (const Masses& m0 : starts) {
        const double total = m0.cellulose + m0.active + m0.char_mass;
        for (double temperature_k = 300.0; temperature_k <= 1000.0; temperature_k += 25.0) {
            for (int decade = -80; decade <= 10; ++decade) { // dt = 1e-8 .. 10 s, 10 per decade
                const double dt = std::pow(10.0, decade / 10.0);
                const StepResult r = integrate(m0, temperature_k, dt, p);
                REQUIRE(r.masses.cellulose >= 0.0);
                REQUIRE(r.masses.active >= 0.0);
                REQUIRE(r.masses.char_mass >= m0.char_mass);
                REQUIRE(r.tar_released >= 0.0);
                REQUIRE(r.gas_released >= 0.0);
                REQUIRE(std::isfinite(r.reaction_heat_j));
                // Residual in long double, so only the kernel's roundings count (about six
                // half-ulps of the total, < 7e-16 of it).
                const long double residual =
                    (static_cast<long double>(r.masses.cellulose) - m0.cellulose) +
                    (static_cast<long double>(r.masses.active) - m0.active) +
                    (static_cast<long double>(r.masses.char_mass) - m0.char_mass) +
                    static_cast<long double>(r.tar_released) + r.gas_released;
                const double relative = static_cast<double>(std::abs(residual)) / total;
                worst = std::max(worst, relative);
                CHECK(relative <= 1e-15);
                ++checked;
            }
        }
    }
    REQUIRE(checked == 4 * 29 * 91);
    WARN("largest relative mass residual of one step: " << worst);
}

TEST_CASE("huge steps are stable: everything converts, nothing overflows", "[unit][chemistry]") {
    const KineticParams p = hu2019_kinetics();
    const StepResult r = integrate({1.0, 0.0, 0.0}, 1000.0, 1e6, p);
    const Rates k = rates(1000.0, p);
    CHECK(r.masses.cellulose == 0.0);
    CHECK(r.masses.active == 0.0);
    CHECK(r.tar_released == Approx(k.k2 / (k.k2 + k.k3)).epsilon(1e-15));
    CHECK(r.tar_released + r.gas_released + r.masses.char_mass == Approx(1.0).epsilon(1e-15));
    // A step of 0 changes nothing.
    const StepResult zero = integrate({0.6, 0.3, 0.1}, 773.0, 0.0, p);
    CHECK(zero.masses.cellulose == 0.6);
    CHECK(zero.masses.active == 0.3);
    CHECK(zero.masses.char_mass == 0.1);
    CHECK(zero.tar_released == 0.0);
    CHECK(zero.gas_released == 0.0);
}

namespace {
// Temperature-free rates (E = 0): k1 = a1, k2 = a2, k3 = a3 exactly.
KineticParams constant_rates(double a1, double a2, double a3) {
    return KineticParams{.primary = {a1, 0.0, 0.0},
                         .tar = {a2, 0.0, 0.0},
                         .char_gas = {a3, 0.0, 0.0},
                         .char_yield = 0.35};
}
} // namespace

TEST_CASE("k1 ≈ K = k2 + k3: no cancellation in the active mass", "[unit][chemistry]") {
    const double t = 0.1;
    const double k_active = 12.0; // k2 = 10, k3 = 2
    int checked = 0;
    for (const double eps : {0.0, 1e-15, 1e-12, -1e-12, 1e-8, -1e-8, 1e-5, -1e-4}) {
        CAPTURE(eps);
        const double k1 = k_active * (1.0 + eps);
        const KineticParams p = constant_rates(k1, 10.0, 2.0);
        const Masses m0{0.7, 0.2, 0.1};
        const StepResult r = integrate(m0, 500.0, t, p);
        // Reference in long double: M_a = M_a0 e^{-K t} + k1 M_c0 t e^{-a t} Σ_n (-z)^n/(n+1)!,
        // z = (b - a) t <= 1.2e-4, a = min(k1, K), b = max; 12 terms leave < 1e-50.
        const long double lk1 = k1, lk = k_active, lt = t;
        const long double a = std::min(lk1, lk), b = std::max(lk1, lk), z = (b - a) * lt;
        long double series = 0.0L, term = 1.0L;
        for (int n = 0; n < 12; ++n) {
            series += term;
            term *= -z / static_cast<long double>(n + 2);
        }
        const long double active_ref =
            0.2L * std::exp(-lk * lt) + lk1 * 0.7L * lt * std::exp(-a * lt) * series;
        // The kernel: exp/expm1 and products, each within an ulp: 1e-14 relative.
        CHECK(std::abs(r.masses.active - static_cast<double>(active_ref)) <=
              1e-14 * static_cast<double>(active_ref));
        // The naive two-exponential quotient loses ~1e-16/z relative (measured 2e-4 at
        // |eps| = 1e-12, NaN at eps = 0): a check this tight tells the two apart.
        if (eps != 0.0 && std::abs(eps) <= 1e-12) {
            const double naive =
                0.2 * std::exp(-k_active * t) +
                k1 * 0.7 * (std::exp(-k1 * t) - std::exp(-k_active * t)) / (k_active - k1);
            CHECK(std::abs(naive - static_cast<double>(active_ref)) > 1e-6 * 1e-4);
        }
        ++checked;
    }
    REQUIRE(checked == 8);
    // Equal activation energies, A1 = A2 + A3: k1 and K agree to an ulp at every temperature.
    const KineticParams p{.primary = {3.0e10, 150e3, 0.0},
                          .tar = {2.0e10, 150e3, 0.0},
                          .char_gas = {1.0e10, 150e3, 0.0},
                          .char_yield = 0.35};
    int temperatures = 0;
    for (double temperature_k = 600.0; temperature_k <= 900.0; temperature_k += 50.0) {
        const Rates k = rates(temperature_k, p);
        const long double kk = static_cast<long double>(k.k2) + k.k3;
        const long double lk1 = k.k1;
        // k1 = K to an ulp: M_a(t) = k1 t e^{-K t} (first order in (k1 - K) t ~ 1e-16 k t).
        const double dt = 1.0 / k.k1;
        const long double ref = lk1 * dt * std::exp(-std::min(lk1, kk) * dt);
        const StepResult r = integrate({1.0, 0.0, 0.0}, temperature_k, dt, p);
        CHECK(std::abs(r.masses.active - static_cast<double>(ref)) <= 1e-14);
        ++temperatures;
    }
    REQUIRE(temperatures == 7);
}

TEST_CASE("one_minus_exp_over is (1 - e^{-z})/z to round-off", "[unit][chemistry]") {
    CHECK(one_minus_exp_over(0.0) == 1.0);
    CHECK(one_minus_exp_over(1e-300) == 1.0);
    CHECK(one_minus_exp_over(1e-10) == Approx(1.0 - 0.5e-10).epsilon(1e-16));
    CHECK(one_minus_exp_over(1.0) == Approx(1.0 - std::exp(-1.0)).epsilon(1e-15));
    CHECK(one_minus_exp_over(1e300) == Approx(1e-300).epsilon(1e-15));
}

TEST_CASE("reaction heat is -Σ ΔH_j m_j (> 0 heats the particle)", "[unit][chemistry]") {
    const KineticParams paper = hu2019_kinetics();
    const Masses m0{0.6, 0.3, 0.1};
    const StepResult r = integrate(m0, 773.0, 0.05, paper);
    // m_1 = cellulose lost, m_2 = tar released, m_3 = char gained + gas released.
    const double m1 = m0.cellulose - r.masses.cellulose;
    const double m3 = (r.masses.char_mass - m0.char_mass) + r.gas_released;
    CHECK(r.converted_primary == Approx(m1).epsilon(1e-14));
    CHECK(r.converted_char_gas == Approx(m3).epsilon(1e-12));
    const double expected = -(0.0 * m1 + 255e3 * r.tar_released - 20e3 * m3);
    CHECK(r.reaction_heat_j == Approx(expected).epsilon(1e-12));
    CHECK(r.reaction_heat_j < 0.0); // tar release is endothermic: the particle is cooled
    // One reaction at a time: the heat is that reaction's -ΔH × its converted mass.
    KineticParams only_primary = paper;
    only_primary.primary.enthalpy_j_per_kg = 1e5;
    only_primary.tar.enthalpy_j_per_kg = 0.0;
    only_primary.char_gas.enthalpy_j_per_kg = 0.0;
    const StepResult r1 = integrate({1.0, 0.0, 0.0}, 773.0, 1e-3, only_primary);
    const double k1 = rates(773.0, paper).k1;
    CHECK(r1.reaction_heat_j == Approx(-1e5 * -std::expm1(-k1 * 1e-3)).epsilon(1e-14));
    KineticParams only_char = paper;
    only_char.tar.enthalpy_j_per_kg = 0.0;
    const StepResult r3 = integrate({0.0, 1.0, 0.0}, 773.0, 0.2, only_char);
    const Rates k = rates(773.0, paper);
    const double m3_ref = k.k3 / (k.k2 + k.k3) * -std::expm1(-(k.k2 + k.k3) * 0.2);
    CHECK(r3.reaction_heat_j == Approx(20e3 * m3_ref).epsilon(1e-13));
    CHECK(r3.reaction_heat_j > 0.0); // k3 is exothermic
}

TEST_CASE("bad state and bad parameters give clear errors", "[unit][chemistry]") {
    using Catch::Matchers::Contains;
    const KineticParams p = hu2019_kinetics();
    REQUIRE_THROWS_MATCHES(integrate({-1e-9, 0.0, 0.0}, 773.0, 1e-3, p), NumericalError,
                           Catch::Matchers::Predicate<NumericalError>([](const NumericalError& e) {
                               return std::string(e.what()).find(
                                          "masses must be finite and >= 0") != std::string::npos;
                           }));
    REQUIRE_THROWS_AS(integrate({0.0, -1.0, 0.0}, 773.0, 1e-3, p), NumericalError);
    REQUIRE_THROWS_AS(integrate({0.0, 0.0, -1.0}, 773.0, 1e-3, p), NumericalError);
    REQUIRE_THROWS_AS(integrate({std::nan(""), 0.0, 0.0}, 773.0, 1e-3, p), NumericalError);
    REQUIRE_THROWS_WITH(integrate({1.0, 0.0, 0.0}, 0.0, 1e-3, p),
                        Contains("T = 0 K") && Contains("temperature must be finite and > 0 K"));
    REQUIRE_THROWS_AS(integrate({1.0, 0.0, 0.0}, -5.0, 1e-3, p), NumericalError);
    REQUIRE_THROWS_WITH(integrate({1.0, 0.0, 0.0}, 773.0, -1e-3, p),
                        Contains("dt = -0.001 s") && Contains("step must be finite and >= 0 s"));
    KineticParams bad = p;
    bad.char_yield = 1.5;
    REQUIRE_THROWS_WITH(validate_kinetic_params(bad, "pyrolysis"),
                        Contains("pyrolysis.char_yield = 1.5") && Contains("in [0, 1]"));
    bad = p;
    bad.tar.pre_exponential_per_s = 0.0;
    REQUIRE_THROWS_WITH(validate_kinetic_params(bad, "pyrolysis"),
                        Contains("pyrolysis.tar.A = 0 1/s: must be finite and > 0"));
    bad = p;
    bad.char_gas.activation_energy_j_per_mol = -1.0;
    REQUIRE_THROWS_WITH(validate_kinetic_params(bad, "pyrolysis"),
                        Contains("pyrolysis.char_gas.E = -1 J/mol"));
    REQUIRE_NOTHROW(validate_kinetic_params(p, "pyrolysis"));
}
