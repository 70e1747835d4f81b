// DPVM weights (PHYSICS.md §3.3): cap fraction, sums, symmetry, boundaries, cell-size check.
#include "base/error.hpp"
#include "coupling/dpvm.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

using namespace pyrobed;
using namespace pyrobed::coupling;

namespace {

// a grid with power-of-two spacings (exact face coordinates): 8 x 4 x 16 cells of 1/8 m
grid::GridGeometry test_grid() {
    grid::GridGeometry g;
    g.lo = {0.0, 0.0, 0.0};
    g.hi = {1.0, 0.5, 2.0};
    g.n = {8, 4, 16}; // spacing 0.125 on every axis
    return g;
}

double stencil_sum(const DpvmStencil& s) {
    double sum = 0.0;
    for (int k = 0; k < s.count; ++k) sum += s.weight[static_cast<std::size_t>(k)];
    return sum;
}

double weight_of(const DpvmStencil& s, const Index3& c) {
    for (int k = 0; k < s.count; ++k)
        if (s.cell[static_cast<std::size_t>(k)] == c) return s.weight[static_cast<std::size_t>(k)];
    return 0.0;
}

} // namespace

TEST_CASE("cap fraction equals the integrated spherical-cap volume", "[unit][dpvm]") {
    // V_cap(s) = ∫_s^r π (r² - z²) dz = π (r² (r - s) - (r³ - s³)/3), divided by 4/3 π r³
    const double r = 0.37;
    for (int k = -20; k <= 20; ++k) {
        const double s = r * k / 20.0;
        const double exact = std::numbers::pi * (r * r * (r - s) - (r * r * r - s * s * s) / 3.0) /
                             (4.0 / 3.0 * std::numbers::pi * r * r * r);
        // and the brief's form h² (3r - h) / (4 r³), h = r - s
        const double h = r - s;
        const double paper = h * h * (3.0 * r - h) / (4.0 * r * r * r);
        CHECK(cap_fraction(s / r) == Approx(exact).margin(1e-15));
        CHECK(cap_fraction(s / r) == Approx(paper).margin(1e-15));
    }
    // brute-force midpoint quadrature of the slices beyond s = 0.3 r (independent of both forms)
    const double s = 0.3 * r;
    const int m = 200000;
    double v = 0.0;
    for (int i = 0; i < m; ++i) {
        const double z = s + (r - s) * (i + 0.5) / m;
        v += std::numbers::pi * (r * r - z * z) * (r - s) / m;
    }
    CHECK(cap_fraction(0.3) ==
          Approx(v / (4.0 / 3.0 * std::numbers::pi * r * r * r)).epsilon(1e-9));
    CHECK(cap_fraction(1.0) == 0.0);
    CHECK(cap_fraction(0.0) == 0.5);
    CHECK(cap_fraction(-1.0) == 1.0);
}

TEST_CASE("DPVM weights sum to 1: exactly per axis and in stencil order", "[unit][dpvm]") {
    const DpvmMapper m(test_grid(), {false, true, false});
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> ux(-0.05, 1.05), uy(-0.05, 0.55), uz(-0.05, 2.05),
        ur(0.001, 0.0625);
    double worst_product_sum = 0.0;
    int eight = 0;
    for (int i = 0; i < 100000; ++i) {
        const Vec3 x{ux(rng), uy(rng), uz(rng)};
        const double r = ur(rng);
        const DpvmStencil s = m.stencil(x, r);
        REQUIRE(s.count >= 1);
        REQUIRE(s.count <= 8);
        CHECK(stencil_sum(s) == 1.0); // exact, by the remainder on the centre's cell
        double prod_sum = 0.0;
        for (int d = 0; d < 3; ++d) {
            const AxisSplit a = m.split(d, x[d], r);
            REQUIRE(a.f[0] + (a.count == 2 ? a.f[1] : 0.0) == 1.0); // exact per axis
            REQUIRE(a.f[0] >= 0.5);
        }
        // the unadjusted products: within 9 u of 1
        const AxisSplit a = m.split(0, x.x, r), b = m.split(1, x.y, r), c = m.split(2, x.z, r);
        for (int p = 0; p < a.count; ++p)
            for (int q = 0; q < b.count; ++q)
                for (int t = 0; t < c.count; ++t)
                    prod_sum += a.f[static_cast<std::size_t>(p)] *
                                b.f[static_cast<std::size_t>(q)] * c.f[static_cast<std::size_t>(t)];
        worst_product_sum = std::max(worst_product_sum, std::abs(prod_sum - 1.0));
        for (int k = 0; k < s.count; ++k) CHECK(s.weight[static_cast<std::size_t>(k)] >= 0.0);
        eight += s.count == 8 ? 1 : 0;
    }
    CHECK(worst_product_sum <= 9.0 * 0x1p-53);
    CHECK(eight > 0); // the sample reaches corners
}

TEST_CASE("DPVM: symmetric positions give symmetric weights", "[unit][dpvm]") {
    const DpvmMapper m(test_grid(), {false, false, false});
    const double r = 0.05;
    // mirror about the face x = 0.5 (between cells 3 and 4), y and z at cell centres
    for (double a : {0.0078125, 0.015625, 0.03125, 0.046875}) { // exact in binary
        const AxisSplit lo = m.split(0, 0.5 - a, r), hi = m.split(0, 0.5 + a, r);
        REQUIRE(lo.count == 2);
        REQUIRE(hi.count == 2);
        CHECK(lo.f[0] == hi.f[0]); // exact: the same distance to the face
        CHECK(lo.f[1] == hi.f[1]);
        CHECK(lo.cell[0] == 3);
        CHECK(hi.cell[0] == 4);
        const DpvmStencil s1 = m.stencil({0.5 - a, 0.1875, 0.5625}, r);
        const DpvmStencil s2 = m.stencil({0.5 + a, 0.1875, 0.5625}, r);
        CHECK(weight_of(s1, {3, 1, 4}) == Approx(weight_of(s2, {4, 1, 4})).margin(1e-16));
        CHECK(weight_of(s1, {4, 1, 4}) == Approx(weight_of(s2, {3, 1, 4})).margin(1e-16));
    }
    // centred on a face: 1/2 each; on an edge: 1/4 each; on a corner: 1/8 each
    const DpvmStencil corner = m.stencil({0.5, 0.25, 1.0}, r);
    REQUIRE(corner.count == 8);
    for (int k = 0; k < 8; ++k) CHECK(corner.weight[static_cast<std::size_t>(k)] == 0.125);
    const DpvmStencil edge = m.stencil({0.5, 0.25, 1.0625}, r);
    REQUIRE(edge.count == 4);
    for (int k = 0; k < 4; ++k) CHECK(edge.weight[static_cast<std::size_t>(k)] == 0.25);
}

TEST_CASE("DPVM: a sphere inside one cell has one weight 1", "[unit][dpvm]") {
    const DpvmMapper m(test_grid(), {false, false, false});
    const DpvmStencil s = m.stencil({0.3125, 0.1875, 0.5625}, 0.05); // cell (2, 1, 4) centre
    REQUIRE(s.count == 1);
    CHECK(s.cell[0] == Index3{2, 1, 4});
    CHECK(s.weight[0] == 1.0);
    // touching a face from inside (s = r, exact in binary) still one cell; a cell exactly one
    // diameter wide
    const DpvmStencil t = m.stencil({0.25 + 0.03125, 0.1875, 0.5625}, 0.03125);
    CHECK(t.count == 1);
    const DpvmStencil full = m.stencil({0.3125, 0.1875, 0.5625}, 0.0625);
    CHECK(full.count == 1);
}

TEST_CASE("DPVM: periodic axes wrap, walls keep the volume in the boundary cell", "[unit][dpvm]") {
    const double r = 0.05;
    SECTION("periodic") {
        const DpvmMapper m(test_grid(), {true, true, true});
        const AxisSplit low = m.split(0, 0.02, r); // crosses x = 0 into cell 7
        REQUIRE(low.count == 2);
        CHECK(low.cell[0] == 0);
        CHECK(low.cell[1] == 7);
        CHECK(low.f[1] == Approx(cap_fraction(0.02 / r)).epsilon(1e-15)); // t = 0.02 (1/r)
        const AxisSplit out = m.split(0, 1.0 + 0.02, r); // drifted past x = 1: cell 0 (wrapped)
        REQUIRE(out.count == 2);
        CHECK(out.cell[0] == 0);
        CHECK(out.cell[1] == 7);
        CHECK(out.f[1] == Approx(low.f[1]).margin(1e-15));
        const AxisSplit top = m.split(1, 0.5 - 0.01, r); // y: crosses 0.5 into cell 0
        REQUIRE(top.count == 2);
        CHECK(top.cell[0] == 3);
        CHECK(top.cell[1] == 0);
    }
    SECTION("walls") {
        const DpvmMapper m(test_grid(), {false, false, false});
        const AxisSplit press = m.split(0, 0.02, r); // pressing into the wall x = 0
        CHECK(press.count == 1);
        CHECK(press.cell[0] == 0);
        CHECK(press.f[0] == 1.0);
        const AxisSplit beyond = m.split(2, 2.0 + 0.01, r); // centre beyond the top wall
        CHECK(beyond.count == 1);
        CHECK(beyond.cell[0] == 15);
        const AxisSplit below = m.split(2, -0.01, r);
        CHECK(below.cell[0] == 0);
        // the same sphere still splits at an interior face
        const AxisSplit inner = m.split(0, 0.125 + 0.02, r);
        CHECK(inner.count == 2);
        CHECK(inner.cell[1] == 0);
    }
    SECTION("one cell along an axis takes the whole sphere") {
        grid::GridGeometry g = test_grid();
        g.n[1] = 1;
        const DpvmMapper m(g, {false, true, false});
        const AxisSplit a = m.split(1, 0.01, r);
        CHECK(a.count == 1);
        CHECK(a.cell[0] == 0);
    }
}

TEST_CASE("DPVM: a cell narrower than the particle is an internal error", "[unit][dpvm]") {
    const DpvmMapper m(test_grid(), {false, false, false});
    CHECK_THROWS_AS(m.stencil({0.5, 0.25, 1.0}, 0.07), InternalError);
    CHECK_THROWS_WITH(m.split(0, 0.5, 0.07),
                      Catch::Contains("exceeds the cell size") && Catch::Contains("along x"));
    CHECK_THROWS_AS(m.split(0, 0.5, 0.0), InternalError);
}

TEST_CASE("cell size check: warning below 1.6 d_p, error below d_p", "[unit][dpvm]") {
    const double d = 0.52e-3;
    grid::GridGeometry g;
    g.lo = {0, 0, 0};
    SECTION("the paper grid passes") {
        g.hi = {0.0381, 0.005, 0.3429};
        g.n = {20, 4, 176};
        const CellSizeCheck c = require_cell_size(g, d);
        CHECK(c.status == CellSizeStatus::ok);
        CHECK(c.axis == 1); // 1.25 mm in depth is the smallest
        CHECK(c.message.empty());
    }
    SECTION("1.5 d_p warns") {
        g.hi = {0.02, 10 * 1.5 * d, 0.02};
        g.n = {10, 10, 10};
        const CellSizeCheck c = require_cell_size(g, d);
        CHECK(c.status == CellSizeStatus::warning);
        CHECK(c.axis == 1);
        CHECK_THAT(c.message, Catch::Contains("0.78 mm along y") &&
                                  Catch::Contains("only 1.5 times") &&
                                  Catch::Contains("diameter 0.52 mm") &&
                                  Catch::Contains("at most 9 cells along y"));
    }
    SECTION("0.9 d_p errors") {
        g.hi = {10 * 0.9 * d, 0.02, 0.02};
        g.n = {10, 10, 10};
        const CellSizeCheck c = check_cell_size(g, d);
        CHECK(c.status == CellSizeStatus::error);
        CHECK(c.axis == 0);
        CHECK_THAT(c.message, Catch::Contains("0.468 mm along x") &&
                                  Catch::Contains("smaller than the largest particle diameter "
                                                  "0.52 mm") &&
                                  Catch::Contains("at most 9 cells along x"));
        CHECK_THROWS_AS(require_cell_size(g, d), InputError);
        CHECK_THROWS_WITH(require_cell_size(g, d), Catch::Contains("0.468 mm"));
    }
    SECTION("a non-physical diameter is an input error") {
        g.hi = {1, 1, 1};
        CHECK_THROWS_AS(check_cell_size(g, 0.0), InputError);
        CHECK_THROWS_AS(check_cell_size(g, -1e-3), InputError);
        CHECK_THROWS_AS(check_cell_size(g, std::nan("")), InputError);
    }
}

TEST_CASE("the compact stencil expands to the stencil's cells and weights bit for bit",
          "[unit][dpvm]") {
    // DpvmSplits is what the coupling stores per particle; its eight entries in stencil_order
    // must be the stencil's entries in the stencil's order, with weight 0 for the entries a
    // missing neighbour leaves out (so every sum over them is the stencil's sum exactly)
    const DpvmMapper m(test_grid(), {false, true, false});
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> ux(-0.05, 1.05), uy(-0.05, 0.55), uz(-0.05, 2.05),
        ur(0.001, 0.0625);
    for (int i = 0; i < 100000; ++i) {
        const Vec3 x{ux(rng), uy(rng), uz(rng)};
        const double r = ur(rng);
        const DpvmStencil s = m.stencil(x, r);
        const DpvmSplits c = m.splits(x, r);
        const auto w = expand_weights(c);
        int k = 0;
        for (std::size_t j = 0; j < 8; ++j) {
            const auto& abc = stencil_order[j];
            const Index3 cell{c.cell[static_cast<std::size_t>(abc[0])][0],
                              c.cell[static_cast<std::size_t>(abc[1])][1],
                              c.cell[static_cast<std::size_t>(abc[2])][2]};
            const bool missing = (abc[0] == 1 && c.cap[0] == 0.0) ||
                                 (abc[1] == 1 && c.cap[1] == 0.0) ||
                                 (abc[2] == 1 && c.cap[2] == 0.0);
            if (missing) {
                REQUIRE(w[j] == 0.0);
                continue;
            }
            REQUIRE(k < s.count);
            REQUIRE(cell == s.cell[static_cast<std::size_t>(k)]);
            REQUIRE(w[j] == s.weight[static_cast<std::size_t>(k)]);
            ++k;
        }
        REQUIRE(k == s.count);
    }
}
