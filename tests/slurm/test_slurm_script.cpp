// The sbatch script of `pyrobed submit` (service/slurm_script.hpp): signal margin, time limits,
// sweep points, the generated text, and the chain logic of the script itself, run by bash with
// stand-ins for srun, sbatch and pyrobed (no Slurm needed; the real one: slurm_chain.py).
#define CATCH_CONFIG_MAIN
#include "base/error.hpp"
#include "monitor/chain.hpp"
#include "service/slurm_script.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

using namespace pyrobed;
using namespace pyrobed::service;
namespace fs = std::filesystem;

namespace {

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

std::string read_file(const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

void write_exec(const fs::path& p, const std::string& text) {
    std::ofstream(p) << text;
    fs::permissions(p, fs::perms::owner_all);
}

SlurmJob job_in(const fs::path& dir) {
    SlurmJob j;
    j.pyrobed = (dir / "bin" / "pyrobed").string();
    j.script_path = (dir / "job.sbatch").string();
    j.run_dirs = {(dir / "run").string()};
    j.log_dir = dir.string();
    j.ranks = 2;
    j.analysis_ranks = 1;
    j.time_limit = "00:05:00";
    j.chain_max = 3;
    j.margin = signal_margin(std::nullopt);
    return j;
}

} // namespace

TEST_CASE("signal margin: measured checkpoint time or the default", "[unit]") {
    CHECK(signal_margin(std::nullopt).seconds == 120);
    CHECK(contains(signal_margin(std::nullopt).reason, "default"));
    CHECK(signal_margin(3.1).seconds == 67); // 2 x 3.1 + 60 = 66.2, rounded up
    CHECK(signal_margin(0.01).seconds == 61);
    CHECK(signal_margin(100.0).seconds == 260);
    CHECK(contains(signal_margin(3.1).reason, "2 x 3.1 s"));
}

TEST_CASE("the newest checkpoint's write time from log.txt", "[unit]") {
    const std::string log =
        "step 100\n[rank 0] checkpoint (every 100 steps): RUN/checkpoints/checkpoint_100.h5, "
        "3.4 MB in 0.031 s\nmore\ncheckpoint (stop): RUN/checkpoints/checkpoint_150.h5, 3.5 MB "
        "in 2.5 s\nend\n";
    REQUIRE(newest_checkpoint_seconds(log).has_value());
    CHECK(*newest_checkpoint_seconds(log) == 2.5);
    CHECK_FALSE(newest_checkpoint_seconds("no checkpoint here\n").has_value());
}

TEST_CASE("Slurm time limits", "[unit]") {
    CHECK(time_limit_seconds("00:05:00") == 300);
    CHECK(time_limit_seconds("24:00:00") == 86400);
    CHECK(time_limit_seconds("1-02:03:04") == 93784);
    CHECK(time_limit_seconds("2-12") == 216000);
    CHECK(time_limit_seconds("10:30") == 630);
    for (const char* bad : {"", "5", "1:2:3:4", "00:00:00", "ab:cd:ef", "-1:00:00"})
        CHECK_THROWS_AS(time_limit_seconds(bad), InputError);
    CHECK_THROWS_WITH(time_limit_seconds("5h"), Catch::Contains("HH:MM:SS"));
}

TEST_CASE("sweep points: Cartesian product named by their values", "[unit]") {
    const auto p = sweep_points({"gas.inlet_velocity_m_s=0.2,0.3", "chemistry.pattern=1,2"});
    REQUIRE(p.size() == 4);
    CHECK(p[0].name == "gas.inlet_velocity_m_s=0.2,chemistry.pattern=1");
    CHECK(p[1].name == "gas.inlet_velocity_m_s=0.2,chemistry.pattern=2");
    CHECK(p[3].name == "gas.inlet_velocity_m_s=0.3,chemistry.pattern=2");
    CHECK(p[2].overrides ==
          std::vector<std::string>{"gas.inlet_velocity_m_s=0.3", "chemistry.pattern=1"});
    CHECK(sweep_points({}).empty());
    CHECK(sweep_points({"a.file=x/y"})[0].name == "a.file=x_y");
    for (const char* bad : {"novalue", "=1,2", "a.b=", "a.b=1,,2", "a.b=1,"})
        CHECK_THROWS_AS(sweep_points({bad}), InputError);
    CHECK_THROWS_WITH(sweep_points({"a=1", "a=2"}), Catch::Contains("swept twice"));
}

TEST_CASE("the sbatch script text", "[unit]") {
    const fs::path dir = fs::temp_directory_path() / "pyrobed_slurm_text";
    auto j = job_in(dir);
    j.partition = "long";
    j.max_hours = 0.5;
    const std::string s = slurm_script(j);
    CHECK(s.rfind("#!/bin/bash\n", 0) == 0);
    CHECK(contains(s, "#SBATCH --ntasks=3\n")); // P + K
    CHECK(contains(s, "#SBATCH --time=00:05:00\n"));
    CHECK(contains(s, "#SBATCH --partition=long\n"));
    CHECK(contains(s, "#SBATCH --signal=B:USR1@120\n"));
    CHECK(contains(s, "# signal margin T = 120 s: the default"));
    CHECK(contains(s, "#SBATCH --output=" + dir.string() + "/slurm-%j.out\n"));
    CHECK_FALSE(contains(s, "#SBATCH --array"));
    CHECK(contains(s, "launch=(srun --kill-on-bad-exit=1)"));
    CHECK(contains(s, "max_hours=0.5\n"));
    CHECK(contains(s, "trap 'got_usr1=1; forward SIGUSR1' USR1"));
    CHECK(contains(s, "--dependency=afterany:"));
    CHECK(contains(s, "chain_max=3\n"));

    j.partition.clear();
    j.launcher = "mpirun";
    j.run_dirs.push_back((dir / "run2").string());
    const std::string a = slurm_script(j);
    CHECK_FALSE(contains(a, "--partition"));
    CHECK(contains(a, "launch=(mpirun -np \"$SLURM_NTASKS\")"));
    CHECK(contains(a, "#SBATCH --array=0-1\n"));
    CHECK(contains(a, "/slurm-%A_%a.out\n"));

    // bash accepts it
    fs::create_directories(dir);
    std::ofstream(dir / "job.sbatch") << a;
    CHECK(std::system(("bash -n " + (dir / "job.sbatch").string()).c_str()) == 0);

    auto bad = job_in(dir);
    bad.time_limit = "00:02:00"; // 120 s: not longer than the 120 s margin
    CHECK_THROWS_WITH(slurm_script(bad), Catch::Contains("not longer than the stop signal"));
    bad = job_in(dir);
    bad.launcher = "aprun";
    CHECK_THROWS_WITH(slurm_script(bad), Catch::Contains("allowed srun, mpirun"));
    bad = job_in(dir);
    bad.chain_max = 0;
    CHECK_THROWS_AS(slurm_script(bad), InputError);
    bad = job_in(dir);
    bad.run_dirs.clear();
    CHECK_THROWS_AS(slurm_script(bad), InputError);
}

// The script's chain logic under bash, with stand-ins on PATH: `srun` runs its arguments,
// `pyrobed` exits with the code in RC_FILE (and makes a checkpoint file as a run would), `sbatch`
// records its arguments and prints a job id.
TEST_CASE("the job script: resubmission on exit 5, the end of the chain otherwise", "[unit]") {
    const fs::path dir = fs::temp_directory_path() / "pyrobed_slurm_chain";
    fs::remove_all(dir);
    fs::create_directories(dir / "bin");
    fs::create_directories(dir / "run");
    write_exec(dir / "bin" / "srun", "#!/bin/bash\nshift\nexec \"$@\"\n");
    write_exec(dir / "bin" / "pyrobed",
               "#!/bin/bash\necho \"pyrobed $*\" >>\"" + (dir / "calls.txt").string() +
                   "\"\nmkdir -p \"" + (dir / "run/checkpoints").string() + "\"\ntouch \"" +
                   (dir / "run/checkpoints/checkpoint_000000000010.h5").string() +
                   "\"\nexit $(<\"" + (dir / "rc.txt").string() + "\")\n");
    write_exec(dir / "bin" / "sbatch", "#!/bin/bash\necho \"sbatch $*\" >>\"" +
                                           (dir / "sbatch.txt").string() +
                                           "\"\necho \"$(( SLURM_JOB_ID + 1 ));cluster\"\n");
    const auto j = job_in(dir);
    std::ofstream(j.script_path) << slurm_script(j);
    const auto run_job = [&](int job_id, int rc) {
        std::ofstream(dir / "rc.txt") << rc << "\n";
        const std::string cmd =
            "env PATH=" + (dir / "bin").string() + ":$PATH SLURM_JOB_ID=" + std::to_string(job_id) +
            " SLURM_NTASKS=3 bash " + j.script_path + " >>" + (dir / "job.log").string() + " 2>&1";
        const int status = std::system(cmd.c_str());
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    };
    const auto chain = [&] {
        auto c = monitor::read_chain(monitor::chain_path((dir / "run").string()));
        REQUIRE(c.has_value());
        return *c;
    };

    // job 1: no checkpoint yet -> run; exit 5 -> the next job, after this one
    CHECK(run_job(11, 5) == 5);
    CHECK(contains(read_file(dir / "calls.txt"), "pyrobed run " + (dir / "run/case.toml").string() +
                                                     " --out " + (dir / "run").string() +
                                                     " --analysis-ranks 1"));
    CHECK(contains(read_file(dir / "sbatch.txt"), "--dependency=afterany:11"));
    auto c = chain();
    CHECK(c.state == "resubmitted");
    CHECK(c.next_job == "12");
    CHECK(c.last_exit_code == 5);
    REQUIRE(c.jobs.size() == 1);
    CHECK(c.jobs[0].command == "run");
    CHECK(c.jobs[0].exit_code == 5);

    // job 2: resume; exit 5 again -> job 3
    CHECK(run_job(12, 5) == 5);
    CHECK(contains(read_file(dir / "calls.txt"), "pyrobed resume " + (dir / "run").string()));
    // job 3 reaches --chain-max = 3: no fourth job
    CHECK(run_job(13, 5) == 5);
    c = chain();
    CHECK(c.state == "chain_max");
    CHECK(c.jobs.size() == 3);
    CHECK(contains(c.message, "--chain-max = 3"));
    std::istringstream calls(read_file(dir / "sbatch.txt"));
    int submissions = 0;
    for (std::string l; std::getline(calls, l);) ++submissions;
    CHECK(submissions == 2);

    // a new chain (chain_start, as `pyrobed submit RUN` writes it), whose first job fails with
    // an input error: one line in the job log, the chain ends at once
    std::ofstream(dir / "run" / "chain_start") << "3\n";
    CHECK(run_job(20, 2) == 2);
    c = chain();
    CHECK(c.state == "stopped");
    CHECK(c.last_exit_code == 2);
    CHECK(c.jobs.size() == 4);
    CHECK(c.next_job.empty());
    CHECK(contains(read_file(dir / "job.log"), "pyrobed chain: exit code 2, input error"));
    CHECK(contains(read_file(dir / "job.log"), "number 1 of at most 3"));
    std::istringstream calls2(read_file(dir / "sbatch.txt"));
    submissions = 0;
    for (std::string l; std::getline(calls2, l);) ++submissions;
    CHECK(submissions == 2);

    // the monitor's lines
    const std::string text = monitor::render_chain(c, [](const std::string& id) {
        return id == "20" ? std::string("COMPLETING") : std::string();
    });
    CHECK(contains(text, "job chain: stopped, 4 job(s) of at most 3, last exit code 2"));
    CHECK(contains(text, "job 11  run"));
    CHECK(contains(text, "exit 2"));
    CHECK(contains(text, "current job 20: COMPLETING (squeue)"));
}
