// Failed writes: disk full (RLIMIT_FSIZE with SIGXFSZ ignored, so write() returns EFBIG) and
// unwritable targets give a CheckpointError naming the file on every rank, leave no .tmp and
// leave older checkpoints intact.
#include "ckpt_test_support.hpp"

#include "checkpoint/h5_file.hpp"
#include "checkpoint/rotation.hpp"

#include <catch2/catch.hpp>

#include <sys/resource.h>

#include <csignal>
#include <filesystem>

using namespace pyrobed::checkpoint;
using pyrobed::checkpoint::test::TempDir;
using pyrobed::checkpoint::test::world_rank;
using pyrobed::checkpoint::test::world_size;

namespace fs = std::filesystem;

namespace {

void write_step(const fs::path& dir, std::int64_t step, std::uint64_t rows) {
    const RowRange mine = even_share(rows, world_rank(), world_size());
    std::vector<double> x(3 * mine.count, 1.0 + static_cast<double>(step));
    Writer w(checkpoint_path(dir, step).string(), MPI_COMM_WORLD, "test");
    w.write_global<double>("particles/x", x, 3);
    w.write_text("case", "text");
    w.attribute("/", "step", step);
    w.commit();
}

/// Limits the size of files this process writes (all ranks) for its lifetime.
class FileSizeLimit {
public:
    explicit FileSizeLimit(rlim_t bytes) {
        getrlimit(RLIMIT_FSIZE, &m_old);
        m_old_handler = std::signal(SIGXFSZ, SIG_IGN);
        rlimit lim = m_old;
        lim.rlim_cur = bytes;
        setrlimit(RLIMIT_FSIZE, &lim);
    }
    ~FileSizeLimit() {
        setrlimit(RLIMIT_FSIZE, &m_old);
        std::signal(SIGXFSZ, m_old_handler);
    }
    FileSizeLimit(const FileSizeLimit&) = delete;
    FileSizeLimit& operator=(const FileSizeLimit&) = delete;

private:
    rlimit m_old{};
    void (*m_old_handler)(int) = nullptr;
};

} // namespace

TEST_CASE("disk full: CheckpointError everywhere, no .tmp, older checkpoints intact",
          "[mpi][ranks1]") {
    // One rank only ([ranks1]: CMake runs it in checkpoint_np1 alone): at more ranks a write
    // failure inside HDF5 1.10's metadata flush can leave the ranks in different collectives
    // (rank 0 fails before MPI_File_sync, the others wait in it): a hang inside HDF5 that no
    // caller can agree its way out of.
    REQUIRE(world_size() == 1);
    TempDir dir;
    write_step(dir.path(), 1, 1000); // small: fits
    const fs::path older = checkpoint_path(dir.path(), 1);
    const auto older_size = fs::file_size(older);
    const fs::path newer = checkpoint_path(dir.path(), 2);
    bool threw = false;
    std::string message;
    {
        FileSizeLimit limit(2u << 20); // 2 MiB; the new checkpoint needs ~7 MB
        try {
            write_step(dir.path(), 2, 300000);
        } catch (const CheckpointError& e) {
            threw = true;
            message = e.what();
        }
    }
    REQUIRE(threw);
    INFO(message);
    CHECK_THAT(message, Catch::Contains("checkpoint_000000000002.h5") &&
                            Catch::Contains("write failed") &&
                            Catch::Contains("file size limit (ulimit -f): 2 MiB") &&
                            Catch::Contains("checkpoint not written"));
    MPI_Barrier(MPI_COMM_WORLD);
    CHECK_FALSE(fs::exists(newer));
    CHECK_FALSE(fs::exists(newer.string() + ".tmp"));
    CHECK(fs::file_size(older) == older_size);
    Reader r(older.string(), MPI_COMM_WORLD);
    CHECK(r.verify().empty());
    // And the next write, with space again, works.
    write_step(dir.path(), 3, 300000);
    CHECK(find_newest_valid(dir.path(), MPI_COMM_WORLD).found->step == 3);
}

TEST_CASE("unwritable targets: CheckpointError naming the file", "[mpi]") {
    TempDir dir;
    write_step(dir.path(), 1, 100);
    CHECK_THROWS_WITH(Writer((dir.path() / "missing/checkpoint_000000000002.h5").string(),
                             MPI_COMM_WORLD, "test"),
                      Catch::Contains("missing") && Catch::Contains("does not exist"));
    // The .tmp name is taken by a directory: H5Fcreate fails.
    const fs::path target = checkpoint_path(dir.path(), 2);
    if (world_rank() == 0) fs::create_directory(target.string() + ".tmp");
    MPI_Barrier(MPI_COMM_WORLD);
    CHECK_THROWS_WITH(Writer(target.string(), MPI_COMM_WORLD, "test"),
                      Catch::Contains("checkpoint_000000000002.h5.tmp") &&
                          Catch::Contains("H5Fcreate failed"));
    // The rename target is a non-empty directory: commit fails after all the data is written.
    const fs::path blocked = checkpoint_path(dir.path(), 3);
    if (world_rank() == 0) {
        fs::create_directories(blocked / "occupied");
    }
    MPI_Barrier(MPI_COMM_WORLD);
    CHECK_THROWS_WITH(write_step(dir.path(), 3, 100),
                      Catch::Contains("cannot rename") &&
                          Catch::Contains("checkpoint_000000000003.h5"));
    CHECK_FALSE(fs::exists(blocked.string() + ".tmp"));
    CHECK(find_newest_valid(dir.path(), MPI_COMM_WORLD).found->step == 1);
}
