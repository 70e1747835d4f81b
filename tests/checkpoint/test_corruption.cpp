// Damaged files: a flipped bit in the raw data of any dataset is found by verify() (Fletcher32)
// on any rank count and makes read_rows throw; truncated, empty, foreign and uncommitted files
// are reported, never a crash or a hang.
#include "ckpt_test_support.hpp"

#include "checkpoint/h5_file.hpp"

#include <catch2/catch.hpp>
#include <hdf5.h>

#include <filesystem>
#include <fstream>

using namespace pyrobed::checkpoint;
using pyrobed::checkpoint::test::TempDir;
using pyrobed::checkpoint::test::world_rank;
using pyrobed::checkpoint::test::world_size;

namespace {

constexpr std::uint64_t big_rows = 300000; // 3 x 8 B x 300k = 7.2 MB: 7 chunks of 1 MiB

/// A committed file with a multi-chunk dataset "big" (written from all ranks), a small one
/// and a replicated one.
void write_sample(const std::string& path) {
    const RowRange mine = even_share(big_rows, world_rank(), world_size());
    std::vector<double> x(3 * mine.count);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(3 * mine.first + i);
    std::vector<std::int64_t> id(mine.count);
    for (std::size_t i = 0; i < id.size(); ++i) id[i] = static_cast<std::int64_t>(mine.first + i);
    Writer w(path, MPI_COMM_WORLD, "test");
    w.write_global<double>("particles/big", x, 3);
    w.write_global<std::int64_t>("particles/id", id);
    w.write_text("case", "a small replicated text dataset");
    w.commit();
}

void copy_on_rank0(const std::string& from, const std::string& to) {
    if (world_rank() == 0) {
        std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing);
    }
    MPI_Barrier(MPI_COMM_WORLD);
}

std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& p : v) s += p + "\n";
    return s;
}

} // namespace

TEST_CASE("a flipped bit in any dataset is detected", "[mpi]") {
    TempDir dir;
    const std::string good = dir / "good.h5";
    write_sample(good);
    {
        Reader r(good, MPI_COMM_WORLD);
        REQUIRE(r.verify().empty());
    }
    struct Target {
        const char* dataset;
        unsigned chunk;
    };
    for (const Target t :
         {Target{"particles/big", 0}, Target{"particles/big", 4}, Target{"particles/big", 6},
          Target{"particles/id", 1}, Target{"case", 0}}) {
        const std::string bad = dir / "bad.h5";
        copy_on_rank0(good, bad);
        if (world_rank() == 0) {
            test::flip_byte(bad, test::chunk_middle_offset(bad, t.dataset, t.chunk));
        }
        MPI_Barrier(MPI_COMM_WORLD);
        INFO("flipped a byte in chunk " << t.chunk << " of " << t.dataset);
        Reader r(bad, MPI_COMM_WORLD);
        const std::vector<std::string> problems = r.verify();
        INFO(joined(problems));
        REQUIRE(problems.size() == 1);
        CHECK_THAT(problems[0], Catch::Contains(std::string("dataset '") + t.dataset + "'") &&
                                    Catch::Contains("Fletcher32"));
        // Reading the damaged rows throws on every rank (and does not hang).
        const std::uint64_t n = r.global_rows(t.dataset);
        const RowRange mine = even_share(n, world_rank(), world_size());
        if (std::string(t.dataset) == "particles/big") {
            CHECK_THROWS_AS(r.read_rows<double>(t.dataset, mine.first, mine.count),
                            CheckpointError);
        } else if (std::string(t.dataset) == "case") {
            CHECK_THROWS_AS(r.read_text(t.dataset), CheckpointError);
        } else {
            CHECK_THROWS_AS(r.read_rows<std::int64_t>(t.dataset, mine.first, mine.count),
                            CheckpointError);
        }
    }
}

TEST_CASE("bit flips outside the data: metadata checksums or verify", "[mpi]") {
    // Flip bytes spread over the whole file: every flip must be reported (by the Reader
    // constructor or by verify) or be in bytes that carry no information (padding, unused
    // header space). None may crash or hang, and at least the data flips must be caught.
    TempDir dir;
    const std::string good = dir / "good.h5";
    write_sample(good);
    const auto size = std::filesystem::file_size(good);
    int detected = 0;
    int tried = 0;
    for (std::uint64_t offset = 0; offset < size; offset += size / 23 + 1) {
        const std::string bad = dir / "meta.h5";
        copy_on_rank0(good, bad);
        if (world_rank() == 0) test::flip_byte(bad, offset);
        MPI_Barrier(MPI_COMM_WORLD);
        ++tried;
        try {
            Reader r(bad, MPI_COMM_WORLD);
            detected += r.verify().empty() ? 0 : 1;
        } catch (const CheckpointError&) {
            ++detected;
        }
    }
    // The file is almost all chunk data (7.2 MB of ~7.3 MB), so nearly every probe hits data.
    CHECK(detected >= tried - 2);
}

TEST_CASE("truncated, empty, foreign and uncommitted files are reported", "[mpi]") {
    TempDir dir;
    const std::string good = dir / "good.h5";
    write_sample(good);
    const auto size = std::filesystem::file_size(good);
    for (const std::uint64_t keep : {std::uint64_t{0}, std::uint64_t{100}, size / 2, size - 1}) {
        const std::string cut = dir / "cut.h5";
        copy_on_rank0(good, cut);
        if (world_rank() == 0) std::filesystem::resize_file(cut, keep);
        MPI_Barrier(MPI_COMM_WORLD);
        INFO("truncated to " << keep << " of " << size << " bytes");
        CHECK_THROWS_WITH(Reader(cut, MPI_COMM_WORLD),
                          Catch::Contains("cut.h5") && Catch::Contains("not a readable HDF5"));
    }
    const std::string text = dir / "text.h5";
    if (world_rank() == 0) std::ofstream(text) << "this is not an HDF5 file\n";
    MPI_Barrier(MPI_COMM_WORLD);
    CHECK_THROWS_WITH(Reader(text, MPI_COMM_WORLD), Catch::Contains("not a readable HDF5"));

    // An HDF5 file that is not a checkpoint.
    const std::string foreign = dir / "foreign.h5";
    if (world_rank() == 0) {
        const hid_t f = H5Fcreate(foreign.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
        H5Fclose(f);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    CHECK_THROWS_WITH(Reader(foreign, MPI_COMM_WORLD), Catch::Contains("not a pyrobed"));

    // A file without the 'complete' attribute (as if the writer died before commit).
    const std::string uncommitted = dir / "uncommitted.h5";
    copy_on_rank0(good, uncommitted);
    if (world_rank() == 0) {
        const hid_t f = H5Fopen(uncommitted.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
        H5Adelete(f, "complete");
        H5Fclose(f);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    Reader r(uncommitted, MPI_COMM_WORLD);
    const std::vector<std::string> problems = r.verify();
    REQUIRE(problems.size() == 1);
    CHECK_THAT(problems[0], Catch::Contains("'complete'"));
}
