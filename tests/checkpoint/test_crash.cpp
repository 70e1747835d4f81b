// Crash safety: a helper process writes checkpoints in a loop and is killed with SIGKILL at
// random moments; after every kill, each checkpoint_*.h5 verifies and find_newest_valid finds
// the newest (once one was committed). Stale .tmp files of killed writers are never taken and
// are pruned by the next writer. Run at one rank ([.crash], its own ctest entry).
#include "ckpt_test_support.hpp"

#include "checkpoint/h5_file.hpp"
#include "checkpoint/rotation.hpp"

#include <catch2/catch.hpp>

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <random>
#include <thread>

extern char** environ;

using namespace pyrobed::checkpoint;
using pyrobed::checkpoint::test::TempDir;

namespace {

/// The environment without the variables of our own MPI launch, so the helper starts as an
/// independent singleton MPI process instead of joining this job.
std::vector<std::string> helper_environment() {
    std::vector<std::string> env;
    for (char** e = environ; *e; ++e) {
        const std::string v = *e;
        const bool ours = v.starts_with("OMPI_") || v.starts_with("PMIX_") ||
                          v.starts_with("OPAL_") || v.starts_with("ORTE_");
        if (!ours || v.starts_with("OMPI_ALLOW_RUN_AS_ROOT")) env.push_back(v);
    }
    return env;
}

struct Child {
    pid_t pid = -1;
    int out = -1; // read end of its stdout
};

Child start_writer(const std::string& dir) {
    int fds[2];
    REQUIRE(::pipe(fds) == 0);
    std::vector<std::string> env = helper_environment();
    std::vector<char*> envp;
    for (std::string& v : env) envp.push_back(v.data());
    envp.push_back(nullptr);
    std::string exe = PYROBED_CRASH_HELPER, mode = "write", d = dir, rows = "100000";
    char* argv[] = {exe.data(), mode.data(), d.data(), rows.data(), nullptr};
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        ::dup2(fds[1], STDOUT_FILENO);
        ::close(fds[0]);
        ::close(fds[1]);
        ::execve(exe.c_str(), argv, envp.data());
        ::_exit(127);
    }
    ::close(fds[1]);
    return {pid, fds[0]};
}

/// Everything the child wrote to stdout so far (non-blocking once it is dead).
std::string drain(int fd) {
    std::string text;
    char buf[4096];
    for (;;) {
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, 0) <= 0) break;
        const ssize_t n = ::read(fd, buf, sizeof buf);
        if (n <= 0) break;
        text.append(buf, static_cast<std::size_t>(n));
    }
    return text;
}

} // namespace

TEST_CASE("checkpoints survive SIGKILL at random moments", "[.crash]") {
    TempDir dir(MPI_COMM_SELF);
    std::mt19937 rng(20261212);
    // Start-up of the helper (singleton MPI init) is ~0.1-0.3 s, one checkpoint ~0.05-0.1 s on
    // an idle machine. Kills land in [0, max_delay]; until a helper has committed a checkpoint
    // (a slow or busy machine) the window widens by a quarter per trial, so that the trials
    // cover the writes after a first checkpoint on any machine: 25 trials, and more (up to 80)
    // until at least 12 of them came after a first checkpoint.
    int max_delay = 700; // ms
    bool committed_once = false;
    int trials_after_commit = 0, trials = 0;
    const int min_trials = 25, wanted_after_commit = 12, max_trials = 80;
    const auto start = std::chrono::steady_clock::now();
    for (;
         trials < min_trials || (trials_after_commit < wanted_after_commit && trials < max_trials);
         ++trials) {
        const int delay = std::uniform_int_distribution<int>(0, max_delay)(rng);
        Child child = start_writer(dir.path().string());
        std::this_thread::sleep_for(std::chrono::milliseconds(delay));
        ::kill(child.pid, SIGKILL);
        int status = 0;
        ::waitpid(child.pid, &status, 0);
        const std::string out = drain(child.out);
        ::close(child.out);
        if (out.find("committed") != std::string::npos) committed_once = true;
        INFO("trial " << trials << ", killed after " << delay << " ms; helper said: " << out);
        CHECK((WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL));

        const std::vector<CheckpointFile> files = list_checkpoints(dir.path());
        for (const CheckpointFile& f : files) {
            Reader r(f.path.string(), MPI_COMM_SELF);
            const std::vector<std::string> problems = r.verify();
            INFO(f.path.string() << (problems.empty() ? "" : ": " + problems.front()));
            CHECK(problems.empty());
        }
        const NewestValid newest = find_newest_valid(dir.path(), MPI_COMM_SELF);
        if (committed_once) {
            ++trials_after_commit;
            REQUIRE(newest.found);
            CHECK(newest.found->step == files.front().step);
            CHECK(newest.skipped.empty());
        } else {
            max_delay += max_delay / 4;
        }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    INFO(trials << " trials in " << seconds << " s, kill window up to " << max_delay << " ms");
    CHECK(committed_once);
    CHECK(trials_after_commit >= wanted_after_commit);
}
