// Rotation and discovery: names, newest-first listing, pruning to N (stale .tmp removed, never
// considered), and find_newest_valid skipping damaged newer files with the reason.
#include "ckpt_test_support.hpp"

#include "checkpoint/h5_file.hpp"
#include "checkpoint/rotation.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace pyrobed::checkpoint;
using pyrobed::checkpoint::test::TempDir;
using pyrobed::checkpoint::test::world_rank;
using pyrobed::checkpoint::test::world_size;

namespace fs = std::filesystem;

namespace {

void write_step(const fs::path& dir, std::int64_t step) {
    const RowRange mine = even_share(50000, world_rank(), world_size());
    std::vector<double> x(mine.count, static_cast<double>(step));
    Writer w(checkpoint_path(dir, step).string(), MPI_COMM_WORLD, "test");
    w.write_global<double>("particles/x", x);
    w.attribute("/", "step", step);
    w.commit();
}

std::vector<std::int64_t> steps_in(const fs::path& dir) {
    std::vector<std::int64_t> steps;
    for (const CheckpointFile& f : list_checkpoints(dir)) steps.push_back(f.step);
    return steps;
}

} // namespace

TEST_CASE("checkpoint file names", "[unit]") {
    CHECK(checkpoint_path("/run/ck", 1000).string() == "/run/ck/checkpoint_000000001000.h5");
    CHECK(checkpoint_path("d", 0).filename() == "checkpoint_000000000000.h5");
    CHECK(checkpoint_path("d", 1234567890123).filename() == "checkpoint_1234567890123.h5");
    CHECK(checkpoint_step("x/checkpoint_000000001000.h5") == 1000);
    CHECK(checkpoint_step("checkpoint_1234567890123.h5") == 1234567890123);
    CHECK_FALSE(checkpoint_step("checkpoint_000000001000.h5.tmp"));
    CHECK_FALSE(checkpoint_step("checkpoint_00000001000.h5")); // 11 digits
    CHECK_FALSE(checkpoint_step("checkpoint_00000000100a.h5"));
    CHECK_FALSE(checkpoint_step("restart_000000001000.h5"));
    CHECK(list_checkpoints("/nonexistent/pyrobed").empty());
}

TEST_CASE("prune keeps the newest N and removes stale .tmp files", "[mpi]") {
    TempDir dir;
    for (const std::int64_t step : {10, 20, 30, 40, 50}) write_step(dir.path(), step);
    if (world_rank() == 0) {
        // A stale .tmp newer than everything, and an unrelated file.
        fs::copy_file(checkpoint_path(dir.path(), 50), dir / "checkpoint_000000000060.h5.tmp");
        std::ofstream(dir / "notes.txt") << "keep me\n";
    }
    MPI_Barrier(MPI_COMM_WORLD);
    CHECK(steps_in(dir.path()) == std::vector<std::int64_t>{50, 40, 30, 20, 10});
    const std::vector<fs::path> removed = prune(dir.path(), 3, MPI_COMM_WORLD);
    CHECK(removed.size() == 3);
    CHECK(steps_in(dir.path()) == std::vector<std::int64_t>{50, 40, 30});
    CHECK_FALSE(fs::exists(dir / "checkpoint_000000000060.h5.tmp"));
    CHECK(fs::exists(dir / "notes.txt"));
    CHECK(prune(dir.path(), 3, MPI_COMM_WORLD).empty());
    prune(dir.path(), 1, MPI_COMM_WORLD);
    CHECK(steps_in(dir.path()) == std::vector<std::int64_t>{50});
}

TEST_CASE("find_newest_valid skips damaged checkpoints and says why", "[mpi]") {
    TempDir dir;
    {
        const NewestValid none = find_newest_valid(dir.path(), MPI_COMM_WORLD);
        CHECK_FALSE(none.found);
        CHECK(none.skipped.empty());
    }
    for (const std::int64_t step : {100, 200, 300}) write_step(dir.path(), step);
    const fs::path p200 = checkpoint_path(dir.path(), 200);
    const fs::path p300 = checkpoint_path(dir.path(), 300);
    if (world_rank() == 0) {
        test::flip_byte(p300.string(), test::chunk_middle_offset(p300.string(), "particles/x", 0));
        fs::resize_file(p200, fs::file_size(p200) / 2);
        // A complete-looking .tmp of a newer step must never be taken.
        fs::copy_file(checkpoint_path(dir.path(), 100), dir / "checkpoint_000000000400.h5.tmp");
    }
    MPI_Barrier(MPI_COMM_WORLD);
    const NewestValid result = find_newest_valid(dir.path(), MPI_COMM_WORLD);
    REQUIRE(result.found);
    CHECK(result.found->step == 100);
    CHECK(result.found->path == checkpoint_path(dir.path(), 100));
    REQUIRE(result.skipped.size() == 2);
    CHECK(result.skipped[0].path == p300);
    CHECK_THAT(result.skipped[0].reason,
               Catch::Contains("particles/x") && Catch::Contains("Fletcher32"));
    CHECK(result.skipped[1].path == p200);
    CHECK_THAT(result.skipped[1].reason, Catch::Contains("not a readable HDF5 file"));
    Reader r(result.found->path.string(), MPI_COMM_WORLD);
    CHECK(r.attribute_int64("/", "step") == 100);
}
