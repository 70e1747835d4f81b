// Helper of the crash-safety test and bench/checkpoint_crash/run (one MPI rank).
//   checkpoint_crash_helper write DIR [ROWS]  writes checkpoints in an endless loop (step =
//       newest in DIR + 1), keeping 3, printing "committed STEP" after each commit; meant to be
//       killed with SIGKILL at a random moment.
//   checkpoint_crash_helper check DIR         exit 0 if every checkpoint_*.h5 of DIR verifies
//       and find_newest_valid finds the newest one; prints one line per problem.
#include "checkpoint/h5_file.hpp"
#include "checkpoint/rotation.hpp"

#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace pyrobed::checkpoint;

namespace {

int write_loop(const std::string& dir, std::uint64_t rows) {
    const std::vector<CheckpointFile> existing = list_checkpoints(dir);
    std::int64_t step = existing.empty() ? 1 : existing.front().step + 1;
    std::vector<double> x(3 * rows);
    std::vector<std::int64_t> id(rows);
    for (;; ++step) {
        for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(step) + 1e-6 * i;
        for (std::size_t i = 0; i < id.size(); ++i)
            id[i] = step * 1000000 + static_cast<std::int64_t>(i);
        Writer w(checkpoint_path(dir, step).string(), MPI_COMM_WORLD, "crash-helper");
        w.write_global<double>("particles/x", x, 3);
        w.write_global<std::int64_t>("particles/id", id);
        w.write_text("case", "[crash]\nstep = " + std::to_string(step) + "\n");
        w.attribute("/", "step", step);
        w.commit();
        prune(dir, 3, MPI_COMM_WORLD);
        std::printf("committed %lld\n", static_cast<long long>(step));
        std::fflush(stdout);
    }
}

int check(const std::string& dir) {
    int bad = 0;
    const std::vector<CheckpointFile> files = list_checkpoints(dir);
    for (const CheckpointFile& f : files) {
        try {
            Reader r(f.path.string(), MPI_COMM_WORLD);
            for (const std::string& p : r.verify()) {
                std::printf("problem: %s\n", p.c_str());
                ++bad;
            }
            if (r.attribute_int64("/", "step") != f.step) {
                std::printf("problem: %s: wrong step attribute\n", f.path.c_str());
                ++bad;
            }
        } catch (const CheckpointError& e) {
            std::printf("problem: %s\n", e.what());
            ++bad;
        }
    }
    const NewestValid newest = find_newest_valid(dir, MPI_COMM_WORLD);
    if (!files.empty() && (!newest.found || newest.found->step != files.front().step)) {
        std::printf("problem: find_newest_valid did not return the newest file\n");
        ++bad;
    }
    std::printf("files %zu newest %lld problems %d\n", files.size(),
                newest.found ? static_cast<long long>(newest.found->step) : -1LL, bad);
    return bad == 0 ? 0 : 1;
}

} // namespace

int main(int argc, char* argv[]) {
    MPI_Init(&argc, &argv);
    int rc = 2;
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "write" && argc >= 3) {
        rc = write_loop(argv[2], argc >= 4 ? std::strtoull(argv[3], nullptr, 10) : 100000);
    } else if (mode == "check" && argc >= 3) {
        rc = check(argv[2]);
    } else {
        std::fprintf(stderr, "usage: %s write DIR [ROWS] | check DIR\n", argv[0]);
    }
    MPI_Finalize();
    return rc;
}
