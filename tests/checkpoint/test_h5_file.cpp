// Writer/Reader round trips at 1-4 ranks: uneven contributions (some ranks none), read back
// with a partition different from the write one; replicated data, text, attributes; errors
// that must surface as the same CheckpointError on every rank.
#include "ckpt_test_support.hpp"

#include "checkpoint/h5_file.hpp"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace pyrobed::checkpoint;
using pyrobed::checkpoint::test::TempDir;
using pyrobed::checkpoint::test::world_rank;
using pyrobed::checkpoint::test::world_size;

namespace {

/// Rows written by `rank`: uneven, and rank 1 writes none.
std::uint64_t rows_of(int rank) {
    return rank == 1 ? 0 : 20000 * static_cast<std::uint64_t>(rank) + 37;
}

std::uint64_t first_row_of(int rank) {
    std::uint64_t first = 0;
    for (int r = 0; r < rank; ++r) first += rows_of(r);
    return first;
}

double x_value(std::uint64_t row, int c) {
    return 0.25 * static_cast<double>(row) + c * 1e-3;
}

} // namespace

TEST_CASE("global datasets round trip with uneven contributions", "[mpi]") {
    const int rank = world_rank();
    const int size = world_size();
    TempDir dir;
    const std::string path = dir / "round_trip.h5";
    const std::uint64_t n = rows_of(rank);
    const std::uint64_t first = first_row_of(rank);
    std::uint64_t total = 0;
    for (int r = 0; r < size; ++r) total += rows_of(r);

    std::vector<double> x;
    std::vector<std::int64_t> id;
    std::vector<std::int32_t> kind;
    std::vector<std::uint64_t> key;
    std::vector<std::uint8_t> flag;
    std::vector<char> letter;
    for (std::uint64_t i = 0; i < n; ++i) {
        const std::uint64_t g = first + i;
        for (int c = 0; c < 3; ++c) x.push_back(x_value(g, c));
        id.push_back(static_cast<std::int64_t>(g) + 1);
        kind.push_back(-static_cast<std::int32_t>(g % 7));
        key.push_back(g * 0x9E3779B97F4A7C15ull);
        flag.push_back(static_cast<std::uint8_t>(g % 251));
        letter.push_back(static_cast<char>('a' + g % 26));
    }
    const std::vector<double> replicated = {1.5, -2.5, 3.25};
    const std::string case_text = "[time]\ndt_s = 1e-6\n";
    {
        Writer w(path, MPI_COMM_WORLD, "0.1.0-test");
        w.write_global<double>("particles/x", x, 3);
        w.write_global<std::int64_t>("particles/id", id);
        w.write_global<std::int32_t>("particles/kind", kind);
        w.write_global<std::uint64_t>("particles/key", key);
        w.write_global<std::uint8_t>("particles/flag", flag);
        w.write_global<char>("particles/letter", letter);
        w.write_global<double>("empty/none", std::span<const double>(), 6);
        w.write_replicated<double>("state/replicated", replicated);
        w.write_replicated<std::int64_t>("state/empty", std::span<const std::int64_t>());
        w.write_text("case", case_text);
        w.attribute("/", "step", std::int64_t{1234567890123});
        w.attribute("/", "time_s", 0.125);
        w.attribute("/", "label", "restart me");
        w.attribute("/", "empty_label", "");
        w.attribute("particles", "count", static_cast<int>(total));
        w.attribute("particles/x", "unit", "m");
        w.attribute("analysis/bins", "n", 12); // group created on demand
        REQUIRE(std::filesystem::exists(w.tmp_path()));
        REQUIRE_FALSE(std::filesystem::exists(path));
        w.commit();
        REQUIRE_FALSE(std::filesystem::exists(w.tmp_path()));
    }
    REQUIRE(std::filesystem::exists(path));

    Reader r(path, MPI_COMM_WORLD);
    CHECK(r.verify().empty());
    CHECK(r.attribute_int64("/", "format_version") == format_version);
    CHECK(r.attribute_string("/", "code_version") == "0.1.0-test");
    CHECK(r.attribute_int64("/", "writer_ranks") == size);
    CHECK(r.attribute_int64("/", "complete") == 1);
    CHECK(r.attribute_int64("/", "step") == 1234567890123);
    CHECK(r.attribute_double("/", "time_s") == 0.125);
    CHECK(r.attribute_string("/", "label") == "restart me");
    CHECK(r.attribute_string("/", "empty_label").empty());
    CHECK(r.attribute_int64("particles", "count") == static_cast<std::int64_t>(total));
    CHECK(r.attribute_string("particles/x", "unit") == "m");
    CHECK(r.attribute_int64("/analysis/bins", "n") == 12);
    CHECK(r.has_attribute("/", "step"));
    CHECK_FALSE(r.has_attribute("/", "nope"));
    CHECK_FALSE(r.has_attribute("nowhere", "step"));
    CHECK(r.exists("particles"));
    CHECK(r.exists("particles/x"));
    CHECK_FALSE(r.exists("particles/y"));
    CHECK(r.datasets() ==
          std::vector<std::string>{"case", "empty/none", "particles/flag", "particles/id",
                                   "particles/key", "particles/kind", "particles/letter",
                                   "particles/x", "state/empty", "state/replicated"});
    CHECK(r.global_rows("particles/x") == total);
    CHECK(r.components("particles/x") == 3);
    CHECK(r.components("particles/id") == 1);
    CHECK(r.global_rows("empty/none") == 0);
    CHECK(r.components("empty/none") == 6);

    // Read with the reverse of an even partition: no rank reads what it wrote (at np > 1).
    const RowRange mine = even_share(total, size - 1 - rank, size);
    const std::vector<double> rx = r.read_rows<double>("particles/x", mine.first, mine.count);
    const std::vector<std::int64_t> rid =
        r.read_rows<std::int64_t>("particles/id", mine.first, mine.count);
    const std::vector<std::int32_t> rkind =
        r.read_rows<std::int32_t>("particles/kind", mine.first, mine.count);
    const std::vector<std::uint64_t> rkey =
        r.read_rows<std::uint64_t>("particles/key", mine.first, mine.count);
    const std::vector<std::uint8_t> rflag =
        r.read_rows<std::uint8_t>("particles/flag", mine.first, mine.count);
    const std::vector<char> rletter = r.read_rows<char>("particles/letter", mine.first, mine.count);
    REQUIRE(rx.size() == 3 * mine.count);
    REQUIRE(rid.size() == mine.count);
    std::uint64_t wrong = 0;
    for (std::uint64_t i = 0; i < mine.count; ++i) {
        const std::uint64_t g = mine.first + i;
        for (int c = 0; c < 3; ++c)
            wrong += rx[3 * i + static_cast<std::uint64_t>(c)] != x_value(g, c);
        wrong += rid[i] != static_cast<std::int64_t>(g) + 1;
        wrong += rkind[i] != -static_cast<std::int32_t>(g % 7);
        wrong += rkey[i] != g * 0x9E3779B97F4A7C15ull;
        wrong += rflag[i] != g % 251;
        wrong += rletter[i] != static_cast<char>('a' + g % 26);
    }
    CHECK(wrong == 0);

    // A slice crossing chunk and rank boundaries, the same on all ranks; and empty slices.
    const std::uint64_t mid = total / 3;
    const std::vector<std::int64_t> slice = r.read_rows<std::int64_t>("particles/id", mid, 5);
    CHECK(slice == std::vector<std::int64_t>{
                       static_cast<std::int64_t>(mid) + 1, static_cast<std::int64_t>(mid) + 2,
                       static_cast<std::int64_t>(mid) + 3, static_cast<std::int64_t>(mid) + 4,
                       static_cast<std::int64_t>(mid) + 5});
    CHECK(r.read_rows<double>("particles/x", total, 0).empty());
    CHECK(r.read_rows<double>("empty/none", 0, 0).empty());
    CHECK(r.read_replicated<double>("state/replicated") == replicated);
    CHECK(r.read_replicated<std::int64_t>("state/empty").empty());
    CHECK(r.read_text("case") == case_text);
}

TEST_CASE("read errors are the same CheckpointError on every rank", "[mpi]") {
    const int rank = world_rank();
    TempDir dir;
    const std::string path = dir / "errors.h5";
    {
        Writer w(path, MPI_COMM_WORLD, "test");
        const std::vector<double> v(10, 1.0);
        w.write_global<double>("v", v);
        w.commit();
    }
    Reader r(path, MPI_COMM_WORLD);
    const auto n = r.global_rows("v");
    CHECK_THROWS_WITH(r.read_rows<std::int64_t>("v", 0, 1),
                      Catch::Contains("dataset 'v'") && Catch::Contains("stored as float64"));
    CHECK_THROWS_WITH(r.read_rows<double>("w", 0, 1), Catch::Contains("no such dataset"));
    // Only the last rank asks for too many rows: every rank throws.
    const std::uint64_t count = rank == world_size() - 1 ? n + 1 : 1;
    CHECK_THROWS_WITH(r.read_rows<double>("v", 0, count), Catch::Contains("but the dataset has"));
    CHECK_THROWS_AS(r.attribute_double("/", "format_version"), CheckpointError);
    CHECK_THROWS_WITH(r.attribute_int64("/", "missing"), Catch::Contains("no such attribute"));
    CHECK_THROWS_WITH(Reader(dir / "missing.h5", MPI_COMM_WORLD),
                      Catch::Contains("missing.h5") && Catch::Contains("no such file"));
}

TEST_CASE("writer errors are collective and leave no file", "[mpi]") {
    const int rank = world_rank();
    const int size = world_size();
    TempDir dir;
    const std::string path = dir / "bad.h5";
    const std::vector<double> v(12, 2.0);
    SECTION("rows not a multiple of components on one rank") {
        Writer w(path, MPI_COMM_WORLD, "test");
        const std::size_t n = rank == size - 1 ? 11 : 12;
        CHECK_THROWS_WITH(w.write_global<double>("x", std::span<const double>(v.data(), n), 3),
                          Catch::Contains("dataset 'x'") &&
                              Catch::Contains("not a whole number of rows"));
        CHECK_FALSE(std::filesystem::exists(w.tmp_path()));
        CHECK_THROWS_WITH(w.commit(), Catch::Contains("after a failure"));
    }
    SECTION("components differ between ranks") {
        if (size > 1) {
            Writer w(path, MPI_COMM_WORLD, "test");
            CHECK_THROWS_WITH(w.write_global<double>("x", v, rank == 0 ? 3 : 4),
                              Catch::Contains("components differ"));
        }
    }
    SECTION("replicated data that differ") {
        if (size > 1) {
            Writer w(path, MPI_COMM_WORLD, "test");
            const std::vector<std::int64_t> mine = {1, 2, rank};
            CHECK_THROWS_WITH(w.write_replicated<std::int64_t>("r", mine),
                              Catch::Contains("contents differ"));
        }
    }
    SECTION("dataset written twice, bad names") {
        Writer w(path, MPI_COMM_WORLD, "test");
        w.write_global<double>("x", v);
        CHECK_THROWS_WITH(w.write_global<double>("x", v), Catch::Contains("already written"));
        Writer w2(path, MPI_COMM_WORLD, "test");
        CHECK_THROWS_WITH(w2.write_global<double>("a//b", v), Catch::Contains("invalid object"));
    }
    SECTION("abandoned writer (no commit) removes its .tmp") {
        std::string tmp;
        {
            Writer w(path, MPI_COMM_WORLD, "test");
            w.write_global<double>("x", v);
            tmp = w.tmp_path();
            CHECK(std::filesystem::exists(tmp));
        }
        MPI_Barrier(MPI_COMM_WORLD);
        CHECK_FALSE(std::filesystem::exists(tmp));
    }
    SECTION("use after commit") {
        Writer w(path, MPI_COMM_WORLD, "test");
        w.commit();
        CHECK_THROWS_WITH(w.write_global<double>("x", v), Catch::Contains("after commit()"));
        CHECK(std::filesystem::exists(path));
        return;
    }
    MPI_Barrier(MPI_COMM_WORLD);
    CHECK_FALSE(std::filesystem::exists(path));
}

TEST_CASE("even_share splits rows contiguously", "[unit]") {
    std::uint64_t next = 0;
    for (int r = 0; r < 4; ++r) {
        const RowRange s = even_share(10, r, 4);
        CHECK(s.first == next);
        CHECK(s.count == (r < 2 ? 3u : 2u));
        next += s.count;
    }
    CHECK(even_share(0, 2, 3).count == 0);
    CHECK(even_share(2, 2, 3).first == 2);
    CHECK(even_share(2, 2, 3).count == 0);
}
