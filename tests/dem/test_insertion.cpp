// Random insertion with overlap rejection: no two particles overlap, also across periodic faces
// (minimum-image distance) when the region spans the whole periodic length.
#include <catch2/catch.hpp>

#include <cmath>

#include "particles/insertion.hpp"

using namespace pyrobed;

namespace {

/// The smallest gap |x_i - x_j| - (r_i + r_j) over all pairs, minimum image on periodic axes.
double smallest_gap(const std::vector<particles::NewParticle>& ps, const Vec3& period) {
    double gap = 1e300;
    for (std::size_t i = 0; i < ps.size(); ++i)
        for (std::size_t j = i + 1; j < ps.size(); ++j) {
            Vec3 d = ps[i].x - ps[j].x;
            for (int a = 0; a < 3; ++a)
                if (period[a] > 0) d[a] -= period[a] * std::round(d[a] / period[a]);
            gap = std::min(gap, std::sqrt(dot(d, d)) - ps[i].radius - ps[j].radius);
        }
    return gap;
}

} // namespace

TEST_CASE("random insertion rejects overlaps with periodic images", "[unit]") {
    // 250 spheres of 1 mm (solid fraction 0.26) in a 10 x 10 x 5 mm box periodic in x and y;
    // centres fill the whole periodic length, so without the images some pairs would overlap
    // across the faces
    particles::InsertRegion r;
    r.kind = particles::InsertRegion::Kind::random;
    r.diameter_m = 1e-3;
    r.lo_m = {0, 0, 0.5e-3};
    r.hi_m = {0.01, 0.01, 4.5e-3};
    r.count = 250;
    r.seed = 3;
    const Vec3 period{0.01, 0.01, 0};
    SECTION("with images") {
        r.period = period;
        r.period_lo = {0, 0, 0};
        const auto ps = particles::generate(r, 0, 2500, {}, 1);
        REQUIRE(ps.size() == 250);
        CHECK(smallest_gap(ps, period) >= 0.0);
        CHECK(smallest_gap(ps, {0, 0, 0}) >= 0.0);
    }
    SECTION("without images (the check can fail)") {
        const auto ps = particles::generate(r, 0, 2500, {}, 1);
        CHECK(smallest_gap(ps, {0, 0, 0}) >= 0.0);
        CHECK(smallest_gap(ps, period) < 0.0);
    }
}
