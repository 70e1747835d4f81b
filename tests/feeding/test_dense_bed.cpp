// The residence-position fields of fed particles (docs/feeding.md): feed_x, feed_y at insertion
// and dense_bed_exit_time, the first time the centre rose above analysis.dense_bed_height_m. The
// scene has no gravity and fed particles that never touch: each flies straight up from the
// floor at the entry speed, so the crossing time has a closed form.
#include "support/scene.hpp"

#include "base/mpi_env.hpp"
#include "simulation/simulation.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace pyrobed;

namespace {

constexpr double d_p = 5e-4;      // m
constexpr double rho = 600;       // kg/m³
constexpr double dt = 5e-7;       // s
constexpr double speed = 2.0;     // m/s, up
constexpr double height = 5e-3;   // m, the dense-bed surface
constexpr double box_z = 8e-3;    // m, the removal box starts here
constexpr double per_steps = 400; // steps between fed particles (0.4 mm apart in z)

/// A 3 x 4 x 10 mm box; one static particle at z = 3 mm beside the feed column; a feeder on
/// z_lo (x in [0, 2] mm, y in [0, 4] mm) shooting particles up; a removal box z >= 8 mm.
testing::Scene rise_scene(long steps, bool with_height = true) {
    testing::Scene s;
    s.hi[0] = 3e-3;
    s.hi[1] = 4e-3;
    s.hi[2] = 10e-3;
    s.density = rho;
    s.dt = dt;
    s.steps = steps;
    const double c[3] = {2.7e-3, 3.5e-3, 3e-3}, v[3] = {0, 0, 0};
    s.inserts = testing::one_particle(c, d_p, v, 5.5e-4);
    const double m_p = rho * std::numbers::pi * d_p * d_p * d_p / 6;
    s.inserts += "[[feeders]]\nmaterial = \"grain\"\ndiameter_m = " + testing::g17(d_p) +
                 "\nmass_flow_kg_s = " + testing::g17(m_p / (per_steps * dt)) +
                 "\nface = \"z_lo\"\nlo_m = [0.0, 0.0]\nhi_m = [0.002, 0.004]\nvelocity_m_s = " +
                 testing::g17(speed) + "\nseed = 5\n";
    s.extra = "[[removal_boxes]]\nlo_m = [0.0, 0.0, " + testing::g17(box_z) +
              "]\nhi_m = [0.003, 0.004, 0.01]\n";
    if (with_height) s.extra += "[analysis]\ndense_bed_height_m = " + testing::g17(height) + "\n";
    return s;
}

int index_of(const std::vector<std::string>& names, const char* name) {
    for (std::size_t k = 0; k < names.size(); ++k)
        if (names[k] == name) return static_cast<int>(k);
    return -1;
}

} // namespace

TEST_CASE("dense_bed_exit_time: the first step above the height; feed_x at insertion", "[mpi]") {
    const long steps = 12000; // 6 ms: the first particles exit after 3.9 ms
    const auto c = testing::make_case(rise_scene(steps));
    REQUIRE(c.analysis.dense_bed_height_m == height);
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    sim.setup();
    const auto& names = sim.exit_event_fields();
    const int at_left = index_of(names, "dense_bed_exit_time");
    const int at_fx = index_of(names, "feed_x"), at_fy = index_of(names, "feed_y");
    const int at_fz = index_of(names, "feed_z");
    REQUIRE(at_left >= 0);
    REQUIRE(at_fx >= 0);
    REQUIRE(at_fy >= 0);
    REQUIRE(at_fz >= 0);
    // the centre enters at z = r and rises by v Δt per step: the crossing comes at the first
    // step with r + v (t - t_b) > h, so t_cross - t_b lies in [τ, τ + Δt], τ = (h - r)/v, to
    // the round-off of the step sums (1e-9 τ)
    const double tau = (height - 0.5 * d_p) / speed;
    std::int64_t checked = 0;
    double worst = 0;
    for (long k = 1; k <= steps; ++k) {
        sim.step();
        for (const auto& e : sim.take_exit_events()) {
            REQUIRE(e.birth_time > 0); // the initial particle stays
            const double left = e.recorded[static_cast<std::size_t>(at_left)];
            REQUIRE(left > 0);
            const double in_bed = left - e.birth_time;
            CHECK(in_bed >= tau * (1 - 1e-9));
            CHECK(in_bed <= tau + dt * (1 + 1e-6));
            worst = std::max(worst, std::abs(in_bed - tau));
            // straight up: x and y as at insertion, exactly (v_x = v_y = 0)
            CHECK(e.recorded[static_cast<std::size_t>(at_fx)] == e.x.x);
            CHECK(e.recorded[static_cast<std::size_t>(at_fy)] == e.x.y);
            // entered touching the floor: z = r
            CHECK(e.recorded[static_cast<std::size_t>(at_fz)] == 0.5 * d_p);
            CHECK(e.x.x >= 0.5 * d_p);
            CHECK(e.x.x <= 2e-3 - 0.5 * d_p);
            ++checked;
        }
    }
    std::int64_t all = 0;
    MPI_Allreduce(&checked, &all, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
    CHECK(all >= 8); // 10 at any rank count: the feed schedule is replicated
    CHECK(worst <= dt * (1 + 1e-6));
    // the particles still inside: -1 below the height, crossed above it (up to one step of
    // drift since); the initial particle (z = 3 mm, at rest) has its start as feed position
    // and never crossed
    const auto left = sim.gather_field("dense_bed_exit_time");
    const auto fx = sim.gather_field("feed_x");
    const auto g = sim.gather();
    if (comm_rank(MPI_COMM_WORLD) == 0) {
        REQUIRE(left.size() == g.id.size());
        int below = 0, above = 0;
        for (std::size_t i = 0; i < g.id.size(); ++i) {
            const double z = g.x[i].z;
            if (g.id[i] == 1) {
                CHECK(fx[i] == g.x[i].x);
                CHECK(left[i] == -1.0);
                continue;
            }
            CHECK(fx[i] == g.x[i].x);
            if (z > height) {
                CHECK(left[i] > 0);
                ++above;
            } else {
                CHECK(left[i] == -1.0);
                ++below;
            }
        }
        CHECK(below > 3);
        CHECK(above > 3);
    }
}

TEST_CASE("dense_bed_exit_time exists only with analysis.dense_bed_height_m", "[mpi]") {
    const auto c = testing::make_case(rise_scene(10, false));
    CHECK_FALSE(c.analysis.dense_bed_height_m.has_value());
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    const auto& names = sim.exit_event_fields();
    CHECK(index_of(names, "dense_bed_exit_time") < 0);
    CHECK(index_of(names, "feed_x") >= 0);
    // the key's range: (0, inf) m
    auto s = rise_scene(10, false);
    s.extra += "[analysis]\ndense_bed_height_m = 0.0\n";
    CHECK_THROWS_WITH(testing::make_case(s),
                      Catch::Contains("dense_bed_height_m") && Catch::Contains("(0, inf)"));
}
