// Stability guards: each numerical problem stops the run with a message naming the particle,
// the position, the step, the likely cause and the remedy.
#include "support/scene.hpp"

#include "base/error.hpp"
#include "simulation/simulation.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

using namespace pyrobed;
using Catch::Matchers::Contains;
using pyrobed::testing::Scene;

namespace {
Scene pair_scene() {
    Scene s;
    s.hi[0] = s.hi[1] = s.hi[2] = 0.01;
    const double c1[3] = {0.004, 0.005, 0.005}, c2[3] = {0.0051, 0.005, 0.005}, v0[3] = {0, 0, 0};
    s.inserts = testing::one_particle(c1, 1e-3, v0) + testing::one_particle(c2, 1e-3, v0);
    return s;
}
} // namespace

TEST_CASE("guard: non-finite particle state", "[unit]") {
    const auto c = testing::make_case(pair_scene());
    simulation::Simulation sim(c, MPI_COMM_SELF);
    sim.setup();
    sim.particles().v[1].y = std::numeric_limits<double>::quiet_NaN();
    const std::uint64_t id = sim.particles().id[1];
    CHECK_THROWS_WITH(sim.check_health(),
                      Contains("particle " + std::to_string(id) + " has a non-finite") &&
                          Contains("at step 0") && Contains("reduce time.dt_s"));
}

TEST_CASE("guard: particle escaping through a wall", "[unit]") {
    const auto c = testing::make_case(pair_scene());
    simulation::Simulation sim(c, MPI_COMM_SELF);
    sim.setup();
    sim.particles().x[0].z = -2e-3;
    CHECK_THROWS_AS(sim.check_health(), NumericalError);
    CHECK_THROWS_WITH(sim.check_health(), Contains("escaped through the z low wall") &&
                                              Contains("position (") && Contains("raise the wall"));
}

TEST_CASE("guard: excessive overlap", "[unit]") {
    auto s = pair_scene();
    s.steps = 10;
    const auto c = testing::make_case(s);
    simulation::Simulation sim(c, MPI_COMM_SELF);
    sim.setup();
    auto& p = sim.particles();
    p.x[1].x = p.x[0].x + 0.7e-3; // 30 % overlap
    sim.step();
    CHECK_THROWS_WITH(sim.check_health(), Contains("% of the smaller diameter") &&
                                              Contains("above stability.overlap_error") &&
                                              Contains("raise stiffness_n_m"));
}

TEST_CASE("guard: collision time against the time step", "[unit]") {
    auto s = pair_scene();
    const double m = 2500 * M_PI / 6 * 1e-9;
    const double tc = M_PI * std::sqrt(0.5 * m / 1600); // ~ e = 1 limit, slightly below t_c
    s.dt = tc / 3;
    {
        const auto c = testing::make_case(s);
        simulation::Simulation sim(c, MPI_COMM_SELF);
        CHECK_THROWS_AS(sim.setup(), InputError);
        simulation::Simulation sim2(c, MPI_COMM_SELF);
        CHECK_THROWS_WITH(sim2.setup(), Contains("t_c/dt = ") && Contains("grain-grain") &&
                                            Contains("stability.tc_ratio_error") &&
                                            Contains("allow_low_tc_ratio"));
    }
    s.extra = "[stability]\nallow_low_tc_ratio = true\n";
    const auto c = testing::make_case(s);
    simulation::Simulation sim(c, MPI_COMM_SELF);
    CHECK_NOTHROW(sim.setup());
    const auto times = sim.collision_times();
    REQUIRE(times.size() == 2); // grain-grain and grain-wall
    CHECK(times[0].ratio < 5);
}

TEST_CASE("a particle that overlaps a wall at insertion is an input error", "[unit]") {
    // A settled bed presses into the walls by ~0.2 % of d (accepted, up to overlap_warn);
    // 10 % is an input error naming the particle and the wall.
    const auto csv = std::filesystem::temp_directory_path() / "pyrobed_wall_overlap.csv";
    Scene s;
    s.hi[0] = s.hi[1] = s.hi[2] = 0.01;
    s.inserts = "[[insert]]\nkind = \"file\"\nmaterial = \"grain\"\ndiameter_m = 0.001\n";
    s.inserts += "file = \"" + csv.string() + "\"\n";
    std::ofstream(csv) << "# x, y, z\n0.005, 0.005, 0.000498\n0.005, 0.005, 0.0054\n";
    {
        simulation::Simulation sim(testing::make_case(s), MPI_COMM_SELF);
        CHECK_NOTHROW(sim.setup()); // 0.2 % of d into the floor
    }
    std::ofstream(csv) << "0.005, 0.005, 0.0004\n";
    simulation::Simulation sim(testing::make_case(s), MPI_COMM_SELF);
    CHECK_THROWS_WITH(sim.setup(), Contains("particle 1 at (0.005, 0.005, 0.0004) m") &&
                                       Contains("overlaps the z wall"));
    std::filesystem::remove(csv);
}
