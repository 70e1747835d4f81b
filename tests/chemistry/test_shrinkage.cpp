// Di Blasi shrinkage (engine/chemistry/shrinkage.hpp) against the PHYSICS.md §3.6 table.
#include "base/error.hpp"
#include "chemistry/kinetics.hpp"
#include "chemistry/shrinkage.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace pyrobed;
using namespace pyrobed::chemistry;

TEST_CASE("final diameters of the four patterns match PHYSICS.md §3.6",
          "[verification][chemistry]") {
    // All wood converted, char 0.023 of the initial mass. The table gives 3 decimals: the
    // exact values lie within half a unit of the last digit, 5e-4.
    const double expected[4] = {1.000, 0.534, 0.632, 0.284};
    const double d0 = 4e-4;
    for (int n = 1; n <= 4; ++n) {
        CAPTURE(n);
        const double d = diameter(d0, {0.0, 0.0, 0.023e-9}, 1e-9, shrinkage_pattern(n));
        CHECK(std::abs(d / d0 - expected[n - 1]) <= 5e-4);
        // at the start d = d0 (V_w0 + V_gi = V_0 for every pattern)
        CHECK(diameter(d0, {1e-9, 0.0, 0.0}, 1e-9, shrinkage_pattern(n)) ==
              Approx(d0).epsilon(1e-15));
        CHECK(diameter(d0, {0.4e-9, 0.6e-9, 0.0}, 1e-9, shrinkage_pattern(n)) ==
              Approx(d0).epsilon(1e-15));
    }
    // pattern 4 (constant density) of a 0.4 mm particle: 0.114 mm (PHYSICS.md §5)
    CHECK(diameter(4e-4, {0.0, 0.0, 0.023}, 1.0, shrinkage_pattern(4)) ==
          Approx(0.114e-3).epsilon(5e-3));
}

TEST_CASE("the diameter decreases monotonically along a pyrolysis path", "[unit][chemistry]") {
    const KineticParams p = hu2019_kinetics();
    const double d0 = 4e-4;
    int checked = 0;
    for (int n = 1; n <= 4; ++n) {
        CAPTURE(n);
        const ShrinkagePattern& pattern = shrinkage_pattern(n);
        Masses m{1.0, 0.0, 0.0};
        double previous = diameter(d0, m, 1.0, pattern);
        for (int step = 0; step < 400; ++step) { // 773 K, 4 ms steps to 1.6 s (fully converted)
            m = integrate(m, 773.0, 4e-3, p).masses;
            const double d = diameter(d0, m, 1.0, pattern);
            CHECK(d <= previous * (1.0 + 1e-15)); // pattern 1 is constant to round-off
            previous = d;
            ++checked;
        }
        if (n == 1)
            CHECK(previous == Approx(d0).epsilon(1e-14));
        else
            CHECK(previous < 0.7 * d0);
    }
    REQUIRE(checked == 1600);
}

TEST_CASE("shrinkage bad input", "[unit][chemistry]") {
    using Catch::Matchers::Contains;
    REQUIRE_THROWS_WITH(shrinkage_pattern(0), Contains("shrinkage pattern = 0: must be 1"));
    REQUIRE_THROWS_AS(shrinkage_pattern(5), InputError);
    const ShrinkagePattern& p = shrinkage_pattern(2);
    REQUIRE_THROWS_AS(diameter(4e-4, {-1.0, 0.0, 0.0}, 1.0, p), NumericalError);
    REQUIRE_THROWS_AS(diameter(4e-4, {1.0, 0.0, 0.0}, 0.0, p), NumericalError);
    REQUIRE_THROWS_AS(diameter(0.0, {1.0, 0.0, 0.0}, 1.0, p), NumericalError);
}
