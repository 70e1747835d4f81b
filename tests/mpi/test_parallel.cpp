// MPI tests (run at 1, 2, 3 and 4 ranks): rank-count invariance, ghost completeness, migration
// (every particle owned exactly once) and pair history across ranks.
#include "support/scene.hpp"

#include "simulation/simulation.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

using namespace pyrobed;
using pyrobed::testing::Scene;

namespace {

using testing::world_rank;
using testing::world_size;

} // namespace

TEST_CASE("the same scene on 1..4 ranks gives the same particle states", "[mpi]") {
    // 1000 steps (issue: 200) of a dense frictional bed; relative difference of positions,
    // velocities and angular velocities to the 1-rank run <= 1e-10. Force sums in another
    // order differ by round-off (1e-16) and grow through the contacts; 1e-10 leaves room for
    // that growth but catches any missing ghost, lost history or wrong migration (those give
    // differences of order 1).
    const auto c = testing::make_case(testing::mixing_scene(1000));
    simulation::GatheredState ref;
    for (int ranks = 1; ranks <= world_size(); ++ranks) {
        MPI_Comm sub = MPI_COMM_NULL;
        MPI_Comm_split(MPI_COMM_WORLD, world_rank() < ranks ? 0 : MPI_UNDEFINED, world_rank(),
                       &sub);
        simulation::GatheredState g;
        long rebuilds = 0;
        if (sub != MPI_COMM_NULL) {
            simulation::Simulation sim(c, sub);
            sim.setup();
            for (long k = 0; k < c.time.steps; ++k) sim.step();
            g = sim.gather();
            rebuilds = sim.rebuilds();
            MPI_Comm_free(&sub);
        }
        if (world_rank() != 0) continue;
        // CHECK, never REQUIRE, on one rank only: the other ranks must reach the same collectives
        CHECK(g.id.size() > 400);
        bool each_once = true;
        for (std::size_t i = 0; i < g.id.size(); ++i) each_once &= g.id[i] == i + 1;
        CHECK(each_once);
        if (ranks == 1) {
            ref = g;
            CHECK(rebuilds > 5);
            continue;
        }
        const double ex = testing::max_rel(ref.x, g.x), ev = testing::max_rel(ref.v, g.v),
                     ew = testing::max_rel(ref.omega, g.omega);
        WARN(ranks << " ranks vs 1: relative difference x " << ex << ", v " << ev << ", omega "
                   << ew);
        CHECK(ex < 1e-10);
        CHECK(ev < 1e-10);
        CHECK(ew < 1e-10);
    }
}

TEST_CASE("ghosts: every particle within range of an owned one is present locally", "[mpi]") {
    auto s = testing::mixing_scene(300);
    const auto c = testing::make_case(s);
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    sim.setup();
    for (long k = 0; k < c.time.steps; ++k) sim.step();
    // global state to every rank
    auto g = sim.gather();
    std::size_t n = g.id.size();
    MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG, 0, MPI_COMM_WORLD);
    g.x.resize(n);
    MPI_Bcast(g.x.data(), static_cast<int>(3 * n), MPI_DOUBLE, 0, MPI_COMM_WORLD);
    const auto& p = sim.particles();
    const double L = s.hi[0] - s.lo[0], range = 2 * 0.5e-3 + s.skin;
    long missing = 0, checked = 0;
    for (std::size_t i = 0; i < p.n_owned(); ++i) {
        for (std::size_t j = 0; j < n; ++j) {
            if (j + 1 == p.id[i]) continue;
            Vec3 dx = g.x[j] - p.x[i]; // global positions (wrapped) vs current local position
            dx.x -= L * std::round(dx.x / L);               // minimum image along periodic x
            if (norm(dx) >= range - 0.5 * s.skin) continue; // within the list range
            ++checked;
            const Vec3 want = p.x[i] + dx;
            bool found = false;
            for (std::size_t k = 0; k < p.n_local() && !found; ++k)
                found = p.id[k] == j + 1 && norm(p.x[k] - want) < 1e-9;
            if (!found) ++missing;
        }
    }
    long total_checked = 0, total_missing = 0;
    MPI_Allreduce(&checked, &total_checked, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
    MPI_Allreduce(&missing, &total_missing, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
    CHECK(total_checked > 1000);
    CHECK(total_missing == 0);
}

TEST_CASE("migration keeps every particle exactly once and balances the load", "[mpi]") {
    const auto c = testing::make_case(testing::mixing_scene(2000));
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    sim.setup();
    const auto n0 = sim.global_particles();
    for (long k = 0; k < c.time.steps; ++k) sim.step();
    CHECK(sim.global_particles() == n0);
    const auto g = sim.gather();
    if (world_rank() == 0) {
        bool each_once = g.id.size() == static_cast<std::size_t>(n0);
        for (std::size_t i = 0; i < g.id.size(); ++i) each_once &= g.id[i] == i + 1;
        CHECK(each_once);
    }
    const auto t = sim.thermo();
    if (world_size() > 1) CHECK(t.imbalance < 1.3);
}
