// Heat-transfer laws (PHYSICS.md §3.4): Gunn against hand-computed values and its Re -> 0
// limit, the contact radius against the intersection circle, the soft-spring correction for
// sand, the PFP kernel's limits and continuity, bitwise symmetry of every pair kernel, and the
// checks of bad input.
#include "base/error.hpp"
#include "thermal/heat_laws.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <random>
#include <utility>

using namespace pyrobed;
using namespace pyrobed::thermal;

namespace {
constexpr double um = 1e-6;
constexpr double lens = 1.04; // Hu et al. 2019: gas layer diameter 1.04 d_p
bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}
} // namespace

TEST_CASE("Gunn Nusselt number against hand-computed values", "[unit][thermal]") {
    // ε = 0.4, Re = 10, Pr = 0.7: a = 7 - 4 + 0.8 = 3.8, b = 1.33 - 0.96 + 0.192 = 0.562,
    //   Pr^⅓ = 0.8879040, Re^0.2 = 1.5848932, Re^0.7 = 5.0118723
    //   Nu = 3.8 (1 + 0.7 · 1.5848932 · 0.8879040) + 0.562 · 5.0118723 · 0.8879040
    //      = 3.8 · 1.9850634 + 2.5009354 = 10.044174
    CHECK(gunn_nusselt(0.4, 10.0, 0.7) == Approx(10.044174).epsilon(1e-7));
    // ε = 1, Re = 100, Pr = 0.7: a = 2, b = 0.13, Re^0.2 = 2.5118864, Re^0.7 = 25.118864
    //   Nu = 2 (1 + 0.7 · 2.5118864 · 0.8879040) + 0.13 · 25.118864 · 0.8879040 = 8.0218478
    CHECK(gunn_nusselt(1.0, 100.0, 0.7) == Approx(8.0218478).epsilon(1e-7));
    // ε = 0.8, Re = 1, Pr = 1: a = 7 - 8 + 3.2 = 2.2, b = 1.33 - 1.92 + 0.768 = 0.178
    //   Nu = 2.2 · 1.7 + 0.178 = 3.918 (exact in decimal; 1e-14 allows the rounding of b)
    CHECK(gunn_nusselt(0.8, 1.0, 1.0) == Approx(3.918).epsilon(1e-14));
    // the conductance h A = π Nu k_f d_p
    CHECK(convective_conductance(3.918, 0.05, 5.2e-4) ==
          Approx(std::numbers::pi * 3.918 * 0.05 * 5.2e-4).epsilon(1e-15));
}

TEST_CASE("Gunn Nusselt number as Re -> 0 is the voidage factor 7 - 10ε + 5ε²", "[unit][thermal]") {
    int checked = 0;
    for (const double eps : {0.35, 0.4, 0.5, 0.8, 1.0}) {
        const double factor = 7.0 - 10.0 * eps + 5.0 * eps * eps;
        CHECK(gunn_nusselt(eps, 0.0, 0.7) == factor);
        // Re = 1e-20: the correction 0.7 Re^0.2 Pr^⅓ = 0.7e-4 · 0.888 (the Re^0.7 term is 1e-14)
        const double nu = gunn_nusselt(eps, 1e-20, 0.7);
        CHECK(nu > factor);
        CHECK(nu == Approx(factor * (1.0 + 0.7e-4 * std::cbrt(0.7))).epsilon(1e-12));
        ++checked;
    }
    CHECK(gunn_nusselt(1.0, 0.0, 0.7) == 2.0); // the single sphere in still gas
    REQUIRE(checked == 5);
}

TEST_CASE("contact radius of equal spheres is sqrt(r² - l²/4)", "[unit][thermal]") {
    const double r = 260 * um;
    int checked = 0;
    for (const double overlap : {1e-9, 1e-7, 1e-6, 5.2e-6, 2.6e-5}) {
        const double l = 2 * r - overlap;
        // 2e-13: the reference form r² - l²/4 loses log10(r²/R_c²) digits to cancellation
        // (up to ~5 at the smallest overlap); the kernel's factored form does not.
        const long double rl = r, ll = l;
        const double expected = static_cast<double>(std::sqrt(rl * rl - ll * ll / 4));
        CHECK(contact_radius(r, r, l) == Approx(expected).epsilon(2e-13));
        ++checked;
    }
    REQUIRE(checked == 5);
    CHECK(contact_radius(r, r, 2 * r) == 0.0);        // just touching
    CHECK(contact_radius(r, r, 2 * r + 1e-9) == 0.0); // apart
}

TEST_CASE("contact radius of unequal spheres is the intersection circle", "[unit][thermal]") {
    // Independent construction: centres at 0 and (l, 0, 0); the circle's plane x from
    // x² + ρ² = r_i², (x - l)² + ρ² = r_j²; the kernel's ρ must put the point (x, ρ, 0) on both
    // spheres. In long double the residuals test the double result to ~1e-15 relative.
    int checked = 0;
    for (const auto& [r_i, r_j] : {std::pair{260 * um, 200 * um}, std::pair{200 * um, 260 * um},
                                   std::pair{260 * um, 57 * um}, std::pair{5e-4, 4.9e-4}}) {
        for (const double overlap_fraction : {1e-6, 1e-3, 1e-2, 0.1}) {
            const double l = (r_i + r_j) * (1.0 - overlap_fraction);
            const double rho = contact_radius(r_i, r_j, l);
            const long double li = l, ri = r_i, rj = r_j, p = rho;
            const long double x = (li * li + ri * ri - rj * rj) / (2 * li);
            const long double on_i = std::sqrt(x * x + p * p);
            const long double on_j = std::sqrt((x - li) * (x - li) + p * p);
            // ρ enters |p| as ρ²/(2r) for a small circle, so the residuals alone are weak;
            // compare ρ with the circle radius recovered in long double too. Tolerance: the
            // double overlap r_i + r_j - l carries the rounding of the sum, eps (r_i + r_j)/δ
            // relative, i.e. eps/f at overlap fraction f, and ρ ~ sqrt(δ) halves it; 2 eps/f
            // + 1e-13 bounds it (2.2e-10 at f = 1e-6).
            const long double rho_i = std::sqrt(ri * ri - x * x);
            CHECK(static_cast<double>(on_i) == Approx(r_i).epsilon(1e-14));
            CHECK(static_cast<double>(on_j) == Approx(r_j).epsilon(1e-14));
            const double tol = 2.0 * 2.2e-16 / overlap_fraction + 1e-13;
            CHECK(rho == Approx(static_cast<double>(rho_i)).epsilon(tol));
            ++checked;
        }
    }
    REQUIRE(checked == 16);
}

TEST_CASE("soft-spring distance for sand (E = 5 GPa, ν = 0.3, k_n = 1600 N/m)", "[unit][thermal]") {
    const double r = 260 * um;
    // E* = E/(2 (1 - ν²)) = 5e9 / 1.82 = 2.7472527e9 Pa; R* = r/2 = 130 µm, sqrt(R*) = 0.011401754
    // K_H = 4/3 · 2.7472527e9 · 0.011401754 = 4.1764668e7 N/m^1.5
    const double e_star = effective_youngs_modulus(5e9, 0.3, 5e9, 0.3);
    CHECK(e_star == Approx(2.7472527e9).epsilon(1e-7));
    CHECK(hertz_stiffness(r, r, e_star) == Approx(4.1764668e7).epsilon(1e-7));
    // δ_0 = (k_n δ / K_H)^(2/3):
    //   δ = 1 µm:   (1600e-6 / 4.1764668e7)^(2/3) = (3.8309894e-11)^(2/3) = 1.1364246e-7 m
    //   δ = 5 µm:   (1.9154947e-10)^(2/3) = 3.3229258e-7 m
    //   δ = 26 µm:  (9.9605725e-10)^(2/3) = 9.9736977e-7 m
    const double expected_delta0[] = {1.1364246e-7, 3.3229258e-7, 9.9736977e-7};
    const double overlaps[] = {1e-6, 5e-6, 2.6e-5};
    int checked = 0;
    for (int n = 0; n < 3; ++n) {
        const double l = 2 * r - overlaps[n];
        const double l_corr = soft_spring_distance(r, r, l, 1600.0, e_star);
        const double delta0 = 2 * r - l_corr;
        CHECK(delta0 == Approx(expected_delta0[n]).epsilon(1e-6));
        // the soft spring overlaps more than real sand would: the corrected contact is smaller
        CHECK(delta0 < overlaps[n]);
        CHECK(contact_radius(r, r, l_corr) < contact_radius(r, r, l));
        ++checked;
    }
    REQUIRE(checked == 3);
    // apart: unchanged
    CHECK(soft_spring_distance(r, r, 2 * r + 1e-6, 1600.0, e_star) == 2 * r + 1e-6);
    // unequal moduli: sand on cellulose (20 MPa), E* = 5e9 · 2e7 / (5e9 · 0.91 + 2e7 · 0.91)
    CHECK(effective_youngs_modulus(5e9, 0.3, 2e7, 0.3) ==
          Approx(5e9 * 2e7 / (0.91 * (5e9 + 2e7))).epsilon(1e-15));
}

TEST_CASE("contact conductance is 4 k_i k_j/(k_i + k_j) R_c", "[unit][thermal]") {
    // sand (1.0) on cellulose (0.1): 4 · 0.1 / 1.1 = 0.363636...; R_c = 10 µm
    CHECK(contact_conductance(1.0, 0.1, 1e-5) == Approx(4.0 * 0.1 / 1.1 * 1e-5).epsilon(1e-15));
    CHECK(contact_conductance(1.0, 1.0, 1e-5) == Approx(2.0 * 1e-5).epsilon(1e-15));
    CHECK(contact_conductance(1.0, 0.1, 0.0) == 0.0);
}

TEST_CASE("PFP conductance: range, limits and continuity", "[unit][thermal]") {
    const double r = 260 * um;
    const double s_min = 1e-6;
    CHECK(pfp_range(r, 200 * um, lens) == lens * r + 200 * um);
    CHECK(pfp_range(200 * um, r, lens) == pfp_range(r, 200 * um, lens));
    // zero at and beyond the lens edge, positive just inside
    const double edge = pfp_range(r, r, lens);
    CHECK(pfp_conductance(r, r, edge, 0.05, lens, s_min) == 0.0);
    CHECK(pfp_conductance(r, r, 2 * edge, 0.05, lens, s_min) == 0.0);
    CHECK(pfp_conductance(r, r, edge * (1 - 1e-12), 0.05, lens, s_min) > 0.0);
    // linear in k_f
    CHECK(pfp_conductance(r, 200 * um, 4.6e-4, 0.05, lens, s_min) ==
          Approx(0.05 * pfp_conductance(r, 200 * um, 4.6e-4, 1.0, lens, s_min)).epsilon(1e-15));
    // continuous where the inner end switches from the axis to the contact circle and where the
    // axis gap crosses s_min (the integrand is continuous in l, so is G; 1e-9 allows the change
    // of G over the 1e-15 m step)
    for (const double rj : {r, 200 * um}) {
        const double touch = r + rj;
        const double g_touch = pfp_conductance(r, rj, touch, 1.0, lens, s_min);
        CHECK(pfp_conductance(r, rj, touch * (1 - 1e-15), 1.0, lens, s_min) ==
              Approx(g_touch).epsilon(1e-9));
        CHECK(pfp_conductance(r, rj, touch * (1 + 1e-15), 1.0, lens, s_min) ==
              Approx(g_touch).epsilon(1e-9));
        const double at_s = touch + s_min;
        CHECK(pfp_conductance(r, rj, at_s * (1 - 1e-15), 1.0, lens, s_min) ==
              Approx(pfp_conductance(r, rj, at_s * (1 + 1e-15), 1.0, lens, s_min)).epsilon(1e-9));
    }
    // apart by much more than s_min, G does not depend on s_min
    CHECK(pfp_conductance(r, r, 2 * r + 5e-6, 1.0, lens, 1e-6) ==
          pfp_conductance(r, r, 2 * r + 5e-6, 1.0, lens, 1e-7));
    // G is largest at touching (an overlap removes the contact disc from the lens), rises as
    // an overlap shrinks and falls as the particles part
    const double rs = 200 * um;
    double previous = pfp_conductance(r, rs, r + rs - 5e-6, 1.0, lens, s_min);
    int steps = 0;
    for (double gap = -4.5e-6; gap <= 0.0; gap += 5e-7, ++steps) {
        const double g = pfp_conductance(r, rs, r + rs + gap, 1.0, lens, s_min);
        CHECK(g > previous);
        previous = g;
    }
    for (double gap = 5e-7; gap < lens * r - r; gap += 5e-7, ++steps) {
        const double g = pfp_conductance(r, rs, r + rs + gap, 1.0, lens, s_min);
        CHECK(g < previous);
        previous = g;
    }
    REQUIRE(steps > 20);
}

TEST_CASE("PFP: the lens circle beyond the smaller sphere's equator stays finite",
          "[unit][thermal]") {
    // outside the precondition (overlap 90 % of a small particle): finite, positive, and
    // continuous where R_out reaches the equator
    const double rk = 260 * um, rl = 57 * um;
    const double l_equator = std::sqrt((lens * rk - rl) * (lens * rk + rl));
    CHECK_FALSE(pfp_geometry_valid(rk, rl, l_equator * (1 - 1e-9), lens));
    CHECK(pfp_geometry_valid(rk, rl, l_equator * (1 + 1e-9), lens));
    const double below = pfp_conductance(rk, rl, l_equator * (1 - 1e-12), 1.0, lens, 1e-6);
    const double above = pfp_conductance(rk, rl, l_equator * (1 + 1e-12), 1.0, lens, 1e-6);
    CHECK(std::isfinite(below));
    CHECK(below > 0.0);
    CHECK(below == Approx(above).epsilon(1e-6));
}

TEST_CASE("pair kernels are bitwise symmetric in the particle order", "[unit][thermal]") {
    std::mt19937_64 rng(20190101);
    std::uniform_real_distribution<double> radius(50 * um, 300 * um);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    int checked = 0;
    for (int n = 0; n < 20000; ++n) {
        double r_i = radius(rng);
        double r_j = n % 4 == 0 ? r_i : (n % 4 == 1 ? r_i * (1 + 1e-9) : radius(rng));
        const double rk = std::max(r_i, r_j), rl = std::min(r_i, r_j);
        // from a 5 % overlap of the smaller particle to beyond the lens edge
        const double l = rk + rl - 0.05 * rl + unit(rng) * (0.05 * rl + 0.05 * rk);
        const double s_min = n % 2 ? 1e-6 : 1e-7;
        const double k_i = 0.05 + unit(rng), k_j = 0.05 + unit(rng);
        CHECK(same_bits(pfp_conductance(r_i, r_j, l, 0.05, lens, s_min),
                        pfp_conductance(r_j, r_i, l, 0.05, lens, s_min)));
        CHECK(same_bits(contact_radius(r_i, r_j, l), contact_radius(r_j, r_i, l)));
        CHECK(same_bits(soft_spring_distance(r_i, r_j, l, 1600.0, 2.7e9),
                        soft_spring_distance(r_j, r_i, l, 1600.0, 2.7e9)));
        CHECK(same_bits(contact_conductance(k_i, k_j, 1e-5), contact_conductance(k_j, k_i, 1e-5)));
        CHECK(same_bits(effective_youngs_modulus(5e9, 0.3, 2e7, 0.25),
                        effective_youngs_modulus(2e7, 0.25, 5e9, 0.3)));
        CHECK(same_bits(pfp_range(r_i, r_j, lens), pfp_range(r_j, r_i, lens)));
        ++checked;
    }
    REQUIRE(checked == 20000);
}
