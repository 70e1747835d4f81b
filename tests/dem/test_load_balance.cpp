// Load balancer: quantile cuts and the choice of block grid (pure functions, no MPI).
#include "decomposition/load_balance.hpp"

#include <catch2/catch.hpp>

using namespace pyrobed::decomposition;

namespace {
CostHistogram bed(int nx, int ny, int nz, int bed_bins) {
    CostHistogram h;
    h.bins = {nx, ny, nz};
    h.cost.assign(static_cast<std::size_t>(nx * ny * nz), 0.0);
    for (int z = 0; z < bed_bins; ++z)
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x)
                h.cost[static_cast<std::size_t>((z * ny + y) * nx + x)] = 10;
    return h;
}
} // namespace

TEST_CASE("quantile cuts split equal cost and keep at least one bin per part", "[unit]") {
    CHECK(quantile_cuts({1, 1, 1, 1}, 2) == std::vector<int>{0, 2, 4});
    CHECK(quantile_cuts({4, 0, 0, 0}, 2) == std::vector<int>{0, 1, 4});
    CHECK(quantile_cuts({0, 0, 0, 0}, 4) == std::vector<int>{0, 1, 2, 3, 4});
    CHECK(quantile_cuts({1, 1, 1, 1, 1, 1, 100}, 3) == std::vector<int>{0, 5, 6, 7});
}

TEST_CASE("a bed at the bottom of a tall column is balanced", "[unit]") {
    // 66 x 8 x 140 bins like the reference box; particles in the bottom 20 % only.
    const auto h = bed(66, 8, 140, 28);
    for (int p : {2, 3, 4, 8}) {
        const auto c = balance(h, p, {0, 0, 0}, {0.0381, 0.005, 0.08});
        INFO(p << " ranks: " << c.dims[0] << "x" << c.dims[1] << "x" << c.dims[2] << " imbalance "
               << c.imbalance);
        CHECK(c.dims[0] * c.dims[1] * c.dims[2] == p);
        CHECK(c.imbalance < 1.1);
        CHECK(c.dims[1] == 1); // never cut the thin 5 mm axis when x or z will do
    }
    // equal-volume z slabs would leave ranks idle: with the cuts forced along z only
    const auto z = balance(h, 4, {1, 1, 4}, {0.0381, 0.005, 0.08});
    CHECK(z.cut_bins[2].back() == 140);
    CHECK(z.cut_bins[2][3] <= 28); // all four slabs inside the bed
    CHECK(z.imbalance < 1.1);
}

TEST_CASE("imbalance is max over mean block cost", "[unit]") {
    auto h = bed(4, 1, 4, 4);
    h.cost[0] = 50; // one hot bin
    const std::array<std::vector<int>, 3> cuts{std::vector<int>{0, 2, 4}, {0, 1}, {0, 4}};
    // blocks: left 7 bins x 10 + 50 = 120, right 80 -> max/mean = 120/100
    CHECK(imbalance_of(h, cuts) == Approx(1.2));
}

TEST_CASE("quantile cuts keep a minimum block width in bins", "[unit]") {
    // all the cost in one bin: with >= 1 bin per part the cut hugs it, with >= 3 every part
    // keeps 3 bins; a factorisation that cannot give each block 3 bins is not offered
    CHECK(quantile_cuts({0, 0, 0, 0, 0, 100, 0, 0, 0}, 3) == std::vector<int>{0, 5, 6, 9});
    CHECK(quantile_cuts({0, 0, 0, 0, 0, 100, 0, 0, 0}, 3, 3) == std::vector<int>{0, 3, 6, 9});
    CHECK(quantile_cuts({1, 1, 1, 1, 1, 1, 1, 1}, 2, 3) == std::vector<int>{0, 4, 8});
    CostHistogram h;
    h.bins = {8, 1, 7};
    h.cost.assign(56, 1.0);
    const auto c = balance(h, 2, {0, 0, 0}, {1.0, 1.0, 1.0}, {3, 3, 3});
    for (std::size_t d = 0; d < 3; ++d)
        for (std::size_t k = 1; c.dims[d] > 1 && k < c.cut_bins[d].size(); ++k)
            CHECK(c.cut_bins[d][k] - c.cut_bins[d][k - 1] >= 3);
    CHECK(c.dims[0] * c.dims[1] * c.dims[2] == 2);
    // 3 blocks of >= 3 bins fit nowhere (8 bins along x, 1 along y, 7 along z)
    CHECK_THROWS(balance(h, 3, {0, 0, 0}, {1.0, 1.0, 1.0}, {3, 3, 3}));
}
