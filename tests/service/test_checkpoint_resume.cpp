// Checkpoints of the DEM state through HDF5 files (run at 1-4 ranks): bitwise continuation on the
// same rank count, round-off agreement on another, the resolved case text kept.
#include "support/scene.hpp"

#include "base/mpi_env.hpp"
#include "checkpoint/rotation.hpp"
#include "service/checkpoints.hpp"
#include "service/simulation_state.hpp"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace pyrobed;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
    const fs::path d =
        fs::absolute("ckpt_" + name + "_np" + std::to_string(comm_size(MPI_COMM_WORLD)));
    if (comm_rank(MPI_COMM_WORLD) == 0) {
        fs::remove_all(d);
        fs::create_directories(d);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    return d;
}

/// Runs `steps` steps from set-up and writes a checkpoint of the state into dir.
void checkpoint_after(const simulation::Case& c, long steps, const fs::path& dir) {
    simulation::Simulation sim(c, MPI_COMM_WORLD);
    sim.setup();
    for (long k = 0; k < steps; ++k) sim.step();
    service::StateRegistry reg;
    reg.add(service::simulation_section(sim, MPI_COMM_WORLD));
    const auto w = service::write_checkpoint(dir, sim.step_count(), sim.time(), reg,
                                             c.resolved_toml, 3, MPI_COMM_WORLD);
    CHECK(w.bytes > 0);
}

} // namespace

TEST_CASE("a checkpoint file continues the run bitwise on the same rank count", "[mpi]") {
    const auto c = testing::make_case(testing::mixing_scene(600));
    const fs::path dir = fresh_dir("bitwise");
    simulation::Simulation whole(c, MPI_COMM_WORLD);
    whole.setup();
    for (int k = 0; k < 600; ++k) whole.step();
    const auto ref = whole.gather();

    checkpoint_after(c, 250, dir);
    const auto found = checkpoint::find_newest_valid(dir, MPI_COMM_WORLD);
    REQUIRE(found.found);
    CHECK(found.found->step == 250);
    CHECK(service::checkpoint_case_text(found.found->path, MPI_COMM_WORLD) == c.resolved_toml);
    simulation::Simulation second(c, MPI_COMM_WORLD);
    service::StateRegistry reg;
    reg.add(service::simulation_section(second, MPI_COMM_WORLD));
    service::read_checkpoint(found.found->path, reg, MPI_COMM_WORLD);
    CHECK(second.step_count() == 250);
    for (int k = 0; k < 350; ++k) second.step();
    const auto got = second.gather();
    CHECK(second.rebuilds() == whole.rebuilds());
    if (comm_rank(MPI_COMM_WORLD) == 0) {
        CHECK(got.id == ref.id);
        CHECK(testing::max_rel(ref.x, got.x) == 0.0);
        CHECK(testing::max_rel(ref.v, got.v) == 0.0);
        CHECK(testing::max_rel(ref.omega, got.omega) == 0.0);
    }
}

TEST_CASE("a checkpoint written on P ranks resumes on 1 rank within round-off", "[mpi]") {
    // written by all ranks, read by rank 0 alone: fresh decomposition and lists; after 100 steps
    // the state agrees with the uninterrupted P-rank run to 1e-10 relative (the bound)
    const auto c = testing::make_case(testing::mixing_scene(350));
    const fs::path dir = fresh_dir("ranks");
    simulation::Simulation whole(c, MPI_COMM_WORLD);
    whole.setup();
    for (int k = 0; k < 350; ++k) whole.step();
    const auto ref = whole.gather();
    checkpoint_after(c, 250, dir);
    MPI_Comm solo = MPI_COMM_NULL;
    MPI_Comm_split(MPI_COMM_WORLD, comm_rank(MPI_COMM_WORLD) == 0 ? 0 : MPI_UNDEFINED, 0, &solo);
    if (solo == MPI_COMM_NULL) return;
    simulation::Simulation second(c, solo);
    service::StateRegistry reg;
    reg.add(service::simulation_section(second, solo));
    service::read_checkpoint(checkpoint::checkpoint_path(dir, 250), reg, solo);
    for (int k = 0; k < 100; ++k) second.step();
    const auto got = second.gather();
    MPI_Comm_free(&solo);
    CHECK(got.id == ref.id);
    const double ex = testing::max_rel(ref.x, got.x), ev = testing::max_rel(ref.v, got.v);
    WARN("resumed on 1 rank from " << comm_size(MPI_COMM_WORLD) << ": relative difference x " << ex
                                   << ", v " << ev);
    CHECK(ex < 1e-10);
    CHECK(ev < 1e-10);
}
