// agree_failure() and its relatives (engine/base/agreed_failure.hpp) at 1-4 ranks: a problem
// found on any subset of the ranks becomes one NumericalError on every rank, carrying the
// message of the lowest failing rank, and the ranks stay in step for the next collective.
// A missing rank in any of these collectives would hang the test: ctest gives it a TIMEOUT.
#include "base/agreed_failure.hpp"
#include "base/error.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>
#include <vector>

using namespace pyrobed;

namespace {

int rank_of(MPI_Comm c) {
    int r = 0;
    MPI_Comm_rank(c, &r);
    return r;
}
int size_of(MPI_Comm c) {
    int s = 0;
    MPI_Comm_size(c, &s);
    return s;
}

/// agree_failure(comm, mine) on this rank: the message it threw, or "" when it returned.
std::string outcome(const std::string& mine) {
    try {
        agree_failure(MPI_COMM_WORLD, mine);
    } catch (const NumericalError& e) {
        return std::string("threw: ") + e.what();
    }
    return "";
}

/// Every rank returns the same value (the ranks are still in step after the agreement).
bool same_on_every_rank(int v) {
    int lo = v, hi = v;
    MPI_Allreduce(MPI_IN_PLACE, &lo, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    MPI_Allreduce(MPI_IN_PLACE, &hi, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return lo == hi;
}

} // namespace

TEST_CASE("agree_failure: no problem anywhere returns on every rank", "[unit][mpi]") {
    CHECK(outcome("").empty());
    CHECK(same_on_every_rank(42));
}

TEST_CASE("agree_failure: a problem on one rank throws on every rank with its message",
          "[unit][mpi]") {
    const int me = rank_of(MPI_COMM_WORLD), n = size_of(MPI_COMM_WORLD);
    int cases = 0;
    for (int failing = 0; failing < n; ++failing) {
        // the failing rank's message is longer than any other rank's buffer would be
        const std::string msg = "cell (3, 1, " + std::to_string(failing) + ") on rank " +
                                std::to_string(failing) + std::string(100 * failing, 'x');
        CHECK(outcome(me == failing ? msg : "") == "threw: " + msg);
        CHECK(same_on_every_rank(failing));
        ++cases;
    }
    CHECK(cases == n);
}

TEST_CASE("agree_failure: with several failing ranks the lowest one's message wins",
          "[unit][mpi]") {
    const int me = rank_of(MPI_COMM_WORLD), n = size_of(MPI_COMM_WORLD);
    // the odd ranks and the last rank fail, each with its own message
    const bool fails = me % 2 == 1 || me == n - 1;
    const int lowest = n == 1 ? 0 : 1;
    const std::string mine = fails ? "problem of rank " + std::to_string(me) : "";
    CHECK(outcome(mine) == "threw: problem of rank " + std::to_string(lowest));
    CHECK(same_on_every_rank(7));
}

TEST_CASE("raise_agreed: the lowest local message, else the fallback, on every rank",
          "[unit][mpi]") {
    const int me = rank_of(MPI_COMM_WORLD), n = size_of(MPI_COMM_WORLD);
    CHECK_THROWS_WITH(raise_agreed(MPI_COMM_WORLD, "", "3 bad faces"), "3 bad faces");
    const std::string mine = me == n - 1 ? "bad face on rank " + std::to_string(me) : "";
    CHECK_THROWS_WITH(raise_agreed(MPI_COMM_WORLD, mine, "3 bad faces"),
                      "bad face on rank " + std::to_string(n - 1));
    CHECK(same_on_every_rank(1));
}

TEST_CASE("failure_vote + raise_failure_of piggyback on the caller's MPI_MIN reduction",
          "[unit][mpi]") {
    const int me = rank_of(MPI_COMM_WORLD), n = size_of(MPI_COMM_WORLD);
    for (int failing = -1; failing < n; ++failing) { // -1: nobody
        int vote = failure_vote(MPI_COMM_WORLD, me == failing);
        MPI_Allreduce(MPI_IN_PLACE, &vote, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
        const std::string mine = me == failing ? "rank " + std::to_string(me) : "";
        if (failing < 0) {
            CHECK(vote == n);
            CHECK_NOTHROW(raise_failure_of(MPI_COMM_WORLD, vote, mine));
        } else {
            CHECK(vote == failing);
            CHECK_THROWS_WITH(raise_failure_of(MPI_COMM_WORLD, vote, mine),
                              "rank " + std::to_string(failing));
        }
    }
    CHECK(same_on_every_rank(3));
}

TEST_CASE("LocalFailure keeps the first problem", "[unit]") {
    LocalFailure f;
    CHECK_FALSE(f.failed());
    f.record("first");
    f.record("second");
    CHECK(f.failed());
    CHECK(f.message() == "first");
    f.clear();
    f.record(""); // an empty message still counts as a failure
    CHECK(f.failed());
    CHECK_FALSE(f.message().empty());
}

TEST_CASE("fault_injection_step reads PYROBED_FAULT_INJECT", "[unit][mpi]") {
    const int me = rank_of(MPI_COMM_WORLD), n = size_of(MPI_COMM_WORLD);
    ::unsetenv("PYROBED_FAULT_INJECT");
    CHECK(fault_injection_step("gas_fraction", MPI_COMM_WORLD) == -1);
    const std::string spec = "gas_fraction:rank=" + std::to_string(n - 1) + ":step=20";
    ::setenv("PYROBED_FAULT_INJECT", spec.c_str(), 1);
    CHECK(fault_injection_step("gas_fraction", MPI_COMM_WORLD) == (me == n - 1 ? 20 : -1));
    CHECK(fault_injection_step("gas_sample", MPI_COMM_WORLD) == -1);
    for (const char* bad : {"gas_fraction", "gas_fraction:rank=1", "gas_fraction:rank=a:step=2",
                            "gas_fraction:rank=1:step=2x", "gas_fraction:step=2:rank=1",
                            "gas_fraction:rank=-1:step=2"}) {
        ::setenv("PYROBED_FAULT_INJECT", bad, 1);
        CHECK_THROWS_AS(fault_injection_step("gas_fraction", MPI_COMM_WORLD), InputError);
    }
    ::unsetenv("PYROBED_FAULT_INJECT");
}
