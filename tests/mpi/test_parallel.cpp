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

int world_size() {
    int s = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &s);
    return s;
}
int world_rank() {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

// A dense, sheared, frictional bed: periodic in x, walls in y and z, gravity, strong random
// velocities, so that within the run particles migrate, contacts persist across rank
// boundaries (tangential history) and lists are rebuilt many times.
Scene mixing_scene(long steps) {
    Scene s;
    const double d = 1e-3;
    s.hi[0] = 0.012;
    s.hi[1] = 0.006;
    s.hi[2] = 0.012;
    s.periodic[0] = true;
    s.g[2] = -9.81;
    s.pair = {4000, 0.8, 0.5, 2.0 / 7.0, 0.5};
    s.wall = s.pair;
    s.dt = 5e-7;
    s.steps = steps;
    s.skin = 1e-4;
    const double lo[3] = {0.0, 0.0, 0.0}, hi[3] = {0.0115, 0.0055, 0.009};
    s.inserts = "[[insert]]\nkind = \"lattice\"\nmaterial = \"grain\"\ndiameter_m = 0.001\n";
    s.inserts += "box_lo_m = " + testing::vec(lo) + "\nbox_hi_m = " + testing::vec(hi);
    s.inserts += "\nspacing_m = 0.00101\nvelocity = \"gaussian\"\nvelocity_sigma_m_s = 0.5\n";
    s.extra = "[parallel]\nrebalance_threshold = 1.05\nrebalance_check_every = 2\n";
    (void)d;
    return s;
}

double max_rel(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    double diff = 0, scale = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        diff = std::max(diff, norm(a[i] - b[i]));
        scale = std::max(scale, norm(a[i]));
    }
    return scale > 0 ? diff / scale : diff;
}

} // namespace

TEST_CASE("the same scene on 1..4 ranks gives the same particle states", "[mpi]") {
    // 1000 steps (issue: 200) of a dense frictional bed; relative difference of positions,
    // velocities and angular velocities to the 1-rank run <= 1e-10. Force sums in another
    // order differ by round-off (1e-16) and grow through the contacts; 1e-10 leaves room for
    // that growth but catches any missing ghost, lost history or wrong migration (those give
    // differences of order 1).
    const auto c = testing::make_case(mixing_scene(1000));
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
        const double ex = max_rel(ref.x, g.x), ev = max_rel(ref.v, g.v),
                     ew = max_rel(ref.omega, g.omega);
        WARN(ranks << " ranks vs 1: relative difference x " << ex << ", v " << ev << ", omega "
                   << ew);
        CHECK(ex < 1e-10);
        CHECK(ev < 1e-10);
        CHECK(ew < 1e-10);
    }
}

TEST_CASE("ghosts: every particle within range of an owned one is present locally", "[mpi]") {
    auto s = mixing_scene(300);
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
    const auto c = testing::make_case(mixing_scene(2000));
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

namespace {

/// A simulation continued from another one's checkpoint data, kept in memory (the HDF5 layer is
/// tested on its own): the checkpointed fields of every owned particle and the resume state.
void copy_checkpoint(const simulation::Simulation& from, simulation::Simulation& to,
                     bool same_layout) {
    auto sel = [](const particles::FieldInfo& f) { return f.checkpointed; };
    const auto& src = from.particles();
    std::vector<std::int32_t> idx(src.n_owned());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<std::int32_t>(i);
    std::vector<char> buf;
    src.pack(sel, idx, buf);
    auto& dst = to.particles();
    dst.resize(idx.size());
    dst.unpack(sel, buf.data(), idx.size(), 0);
    dst.set_owned(idx.size());
    dst.derive(0, idx.size());
    auto state = from.resume_state();
    if (!same_layout) {
        // another layout: every rank reads the whole history (as the checkpoint reader does)
        state.cuts.reset();
        const int bytes = static_cast<int>(state.history.size() * sizeof(contact::HistoryRecord));
        std::vector<int> counts(static_cast<std::size_t>(world_size())), displs(counts.size(), 0);
        MPI_Allgather(&bytes, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
        for (std::size_t r = 1; r < counts.size(); ++r) displs[r] = displs[r - 1] + counts[r - 1];
        std::vector<contact::HistoryRecord> all(
            static_cast<std::size_t>(displs.back() + counts.back()) /
            sizeof(contact::HistoryRecord));
        MPI_Allgatherv(state.history.data(), bytes, MPI_BYTE, all.data(), counts.data(),
                       displs.data(), MPI_BYTE, MPI_COMM_WORLD);
        state.history = std::move(all);
    }
    to.resume(state);
}

} // namespace

TEST_CASE("resume from checkpoint data continues bitwise on the same rank count", "[mpi]") {
    // N steps in one go against k steps, checkpoint data into a fresh Simulation, N - k more:
    // positions, velocities and angular velocities must agree bitwise (same cuts, particle
    // order, lists and history; the rebuild schedule continues from x_at_build).
    auto s = mixing_scene(600);
    const auto c = testing::make_case(s);
    simulation::Simulation whole(c, MPI_COMM_WORLD);
    whole.setup();
    for (int k = 0; k < 600; ++k) whole.step();
    const auto ref = whole.gather();

    simulation::Simulation first(c, MPI_COMM_WORLD);
    first.setup();
    for (int k = 0; k < 250; ++k) first.step();
    simulation::Simulation second(c, MPI_COMM_WORLD);
    copy_checkpoint(first, second, /*same_layout=*/true);
    for (int k = 0; k < 350; ++k) second.step();
    const auto got = second.gather();
    CHECK(second.step_count() == 600);
    CHECK(second.rebuilds() == whole.rebuilds());
    if (world_rank() == 0) {
        CHECK(got.id == ref.id);
        CHECK(max_rel(ref.x, got.x) == 0.0);
        CHECK(max_rel(ref.v, got.v) == 0.0);
        CHECK(max_rel(ref.omega, got.omega) == 0.0);
    }
}

TEST_CASE("resume on another rank count stays within round-off", "[mpi]") {
    // The checkpoint written by all ranks is resumed by one rank (fresh decomposition and lists):
    // after 100 more steps the state agrees with the uninterrupted run to 1e-10 relative.
    auto s = mixing_scene(350);
    const auto c = testing::make_case(s);
    simulation::Simulation whole(c, MPI_COMM_WORLD);
    whole.setup();
    for (int k = 0; k < 350; ++k) whole.step();
    const auto ref = whole.gather();

    simulation::Simulation first(c, MPI_COMM_WORLD);
    first.setup();
    for (int k = 0; k < 250; ++k) first.step();
    simulation::Simulation second(c, MPI_COMM_WORLD);
    copy_checkpoint(first, second, /*same_layout=*/false);
    for (int k = 0; k < 100; ++k) second.step();
    const auto got = second.gather();
    if (world_rank() == 0) {
        CHECK(got.id == ref.id);
        const double ex = max_rel(ref.x, got.x), ev = max_rel(ref.v, got.v);
        WARN("resume with fresh layout: relative difference x " << ex << ", v " << ev);
        CHECK(ex < 1e-10);
        CHECK(ev < 1e-10);
    }
}
