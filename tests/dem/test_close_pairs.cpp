// The start-up pair finder (particles/close_pairs.hpp) against testing every pair, and the
// initial-particle check shared by `pyrobed check` and `run` (simulation/particle_check.hpp).
#include "particles/close_pairs.hpp"
#include "particles/insertion.hpp"
#include "simulation/particle_check.hpp"
#include "simulation/scene.hpp"
#include "support/scene.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace pyrobed;
using Catch::Matchers::Contains;

namespace {

/// n spheres of radius r_lo..r_hi at random in the box (counter-based numbers, seed s), with
/// `coincident` copies of earlier particles' centres appended (distance exactly 0).
void random_spheres(std::size_t n, const particles::PairBox& box, double r_lo, double r_hi,
                    std::uint64_t s, std::size_t coincident, std::vector<Vec3>& x,
                    std::vector<double>& r) {
    std::uint64_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
        Vec3 p;
        for (int d = 0; d < 3; ++d)
            p[d] = box.lo[d] + (box.hi[d] - box.lo[d]) * particles::uniform01(s, k++);
        x.push_back(p);
        r.push_back(r_lo + (r_hi - r_lo) * particles::uniform01(s, k++));
    }
    for (std::size_t c = 0; c < coincident; ++c) {
        x.push_back(x[(7 * c) % n]);
        r.push_back(r_lo);
    }
}

bool same_pairs(const std::vector<particles::OverlapPair>& a,
                const std::vector<particles::OverlapPair>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        // the same expression on the same doubles: exactly equal
        if (a[i].a != b[i].a || a[i].b != b[i].b || a[i].distance_m != b[i].distance_m ||
            a[i].overlap_ratio != b[i].overlap_ratio)
            return false;
    return true;
}

} // namespace

TEST_CASE("the cell-list pair finder finds exactly the pairs of the brute-force search", "[unit]") {
    // 2000 spheres of two sizes (radius ratio 3) in a box where about half of them overlap some
    // other: every axis combination of walls and periodic faces (periodic pairs across the
    // faces are minimum images), overlap thresholds 0 (every contact) and 0.25.
    const particles::PairBox walls{{0, 0, 0}, {0.02, 0.01, 0.03}, {false, false, false}};
    std::size_t checked_pairs = 0, periodic_images = 0, coincident = 0;
    for (const std::array<bool, 3> periodic :
         {std::array<bool, 3>{false, false, false}, std::array<bool, 3>{true, false, false},
          std::array<bool, 3>{true, true, true}}) {
        particles::PairBox box = walls;
        box.periodic = periodic;
        std::vector<Vec3> x;
        std::vector<double> r;
        random_spheres(2000, box, 2e-4, 6e-4, 11, 5, x, r);
        for (const double threshold : {0.0, 0.25}) {
            const auto fast = particles::find_overlapping_pairs(x, r, box, threshold);
            const auto slow = particles::find_overlapping_pairs_brute_force(x, r, box, threshold);
            CHECK(same_pairs(fast, slow));
            CHECK(fast.size() > 100); // the test checks something
            checked_pairs += fast.size();
            for (const auto& p : slow) {
                coincident += p.distance_m == 0;
                if (periodic[0] && std::fabs(x[p.a].x - x[p.b].x) > 0.01) ++periodic_images;
            }
        }
    }
    CHECK(checked_pairs > 1000);
    CHECK(coincident == 5 * 3 * 2); // the copies, at both thresholds and every box
    CHECK(periodic_images > 0);     // pairs across a periodic face were found
}

TEST_CASE("the pair finder's cells hold particles outside the box and few-cell periodic axes",
          "[unit]") {
    // a box only 3 r_max wide (one cell per axis: the 27 neighbour cells are that one cell,
    // each once) with particles also beyond the walls (in the boundary cells)
    const particles::PairBox box{{0, 0, 0}, {1.5e-3, 1.5e-3, 1.5e-3}, {true, false, true}};
    std::vector<Vec3> x;
    std::vector<double> r;
    random_spheres(300, particles::PairBox{{-1e-3, -1e-3, -1e-3}, {2.5e-3, 2.5e-3, 2.5e-3}}, 4e-4,
                   5e-4, 3, 2, x, r);
    const auto fast = particles::find_overlapping_pairs(x, r, box, 0.1);
    CHECK(same_pairs(fast, particles::find_overlapping_pairs_brute_force(x, r, box, 0.1)));
    CHECK(fast.size() > 50);
    // skipped particles are in no pair
    std::vector<char> skip(x.size(), 0);
    skip[fast.front().a] = 1;
    for (const auto& p : particles::find_overlapping_pairs(x, r, box, 0.1, &skip))
        CHECK((p.a != fast.front().a && p.b != fast.front().a));
}

TEST_CASE("the initial-particle check names the CSV rows of outside, coincident and overlapping "
          "particles",
          "[unit]") {
    const auto csv = std::filesystem::temp_directory_path() / "pyrobed_particle_check.csv";
    testing::Scene s;
    s.inserts = "[[insert]]\nkind = \"file\"\nmaterial = \"grain\"\ndiameter_m = 0.001\nfile = \"" +
                csv.string() + "\"\n";
    // line 2: outside (z < 0); lines 3 and 5 coincident; 6 and 7 overlap by 40 % of d; line 8
    // alone, touching the floor by 0.2 % of d (accepted)
    std::ofstream(csv) << "# x, y, z\n0.005, 0.005, -0.001\n0.002, 0.002, 0.002\n\n"
                          "0.002, 0.002, 0.002\n0.008, 0.008, 0.008\n0.008, 0.008, 0.0086\n"
                          "0.005, 0.002, 0.000498\n";
    const auto c = testing::make_case(s);
    const auto ps = simulation::generate_case_particles(c);
    const auto problems = simulation::check_initial_particles(c, ps);
    CHECK(problems.outside == 1);
    CHECK(problems.coincident == 1);
    CHECK(problems.overlapping == 1);
    const std::string report = problems.report();
    CHECK_THAT(report, Contains(csv.string() + ":2: particle 1 at (0.005, 0.005, -0.001) m, "
                                               "radius 0.0005 m lies outside the domain") &&
                           Contains("domain z from 0 to 0.01 m"));
    CHECK_THAT(report, Contains("coincident particles (distance 0): " + csv.string() + ":3:") &&
                           Contains("and " + csv.string() + ":5: particle 3"));
    CHECK_THAT(report, Contains(csv.string() + ":6:") && Contains(csv.string() + ":7:") &&
                           Contains("overlap 40 % of the smaller diameter, above "
                                    "stability.overlap_error = 25 %"));
    CHECK_THAT(report, !Contains(":8:"));
    std::filesystem::remove(csv);
}

TEST_CASE("the initial-particle check stops particles of no size before anything divides by it",
          "[unit]") {
    // diameter_m = 5e-324 m is inside the schema's (0, inf) but halves to a radius of 0 (found
    // by the fuzz run: the gas grid check then failed with a message naming no key)
    testing::Scene s;
    const double c[3] = {0.005, 0.005, 0.005}, v[3] = {0, 0, 0};
    s.inserts = testing::one_particle(c, 5e-324, v, 0.001);
    const auto cs = testing::make_case(s);
    const auto problems =
        simulation::check_initial_particles(cs, simulation::generate_case_particles(cs));
    CHECK(problems.degenerate == 1);
    CHECK_THAT(problems.report(), Contains("1 particle of zero or infinite size or mass") &&
                                      Contains("insert[0] at ") &&
                                      Contains("radius 0 m and mass 0 kg") &&
                                      Contains("grain.density_kg_m3 = 2500"));
}
