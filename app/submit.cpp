// `pyrobed submit` (app/submit.hpp, docs/cluster.md): run directories, the sbatch script of the
// job chain (service/slurm_script.hpp) and its submission.
#include "app/submit.hpp"

#include "app/exit_codes.hpp"
#include "base/error.hpp"
#include "checkpoint/rotation.hpp"
#include "monitor/chain.hpp"
#include "service/slurm_script.hpp"
#include "simulation/case_schema.hpp"

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace pyrobed::app {

namespace {

std::string read_file(const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

std::string absolute_path(const fs::path& p) {
    return fs::absolute(p).lexically_normal().string();
}

bool has_checkpoints(const fs::path& run_dir) {
    return !checkpoint::list_checkpoints(run_dir / "checkpoints").empty();
}

/// Lines of the chain record kept from an earlier chain of the same run (the jobs), with the
/// state of a job just submitted.
void record_queued(const fs::path& run_dir, const std::string& job_id, int chain_max) {
    const std::string path = monitor::chain_path(run_dir.string());
    monitor::ChainRecord c;
    if (auto old = monitor::read_chain(path)) c = *old;
    c.state = "queued";
    c.message = "job " + job_id + " submitted";
    c.current_job.clear();
    c.next_job = job_id;
    c.chain_max = chain_max;
    monitor::write_chain(path, c);
}

std::vector<std::string>& saved_environment() {
    static std::vector<std::string> env;
    return env;
}

/// Runs `argv` with the environment from before MPI_Init (remember_environment), returns (exit
/// status, stdout and stderr).
std::pair<int, std::string> run_command(const std::vector<std::string>& argv) {
    std::vector<char*> args, envp;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    for (const auto& e : saved_environment()) envp.push_back(const_cast<char*>(e.c_str()));
    envp.push_back(nullptr);
    int fds[2];
    if (pipe(fds) != 0) return {127, "cannot create a pipe for " + argv[0]};
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
    posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    pid_t pid = 0;
    const int err = posix_spawnp(&pid, argv[0].c_str(), &actions, nullptr, args.data(),
                                 saved_environment().empty() ? environ : envp.data());
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    std::string out;
    if (err == 0) {
        std::array<char, 256> buf{};
        for (ssize_t n; (n = read(fds[0], buf.data(), buf.size())) > 0;)
            out.append(buf.data(), static_cast<std::size_t>(n));
    }
    close(fds[0]);
    if (err != 0) return {127, "cannot start " + argv[0] + ": " + std::strerror(err)};
    int status = 0;
    waitpid(pid, &status, 0);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : 128, out};
}

} // namespace

void remember_environment() {
    auto& env = saved_environment();
    env.clear();
    for (char** e = environ; *e; ++e) env.emplace_back(*e);
}

int cmd_submit(const SubmitRequest& q) {
    service::SlurmJob job;
    job.pyrobed = fs::read_symlink("/proc/self/exe").string();
    job.ranks = q.ranks;
    job.analysis_ranks = q.analysis_ranks;
    job.time_limit = q.time_limit;
    job.partition = q.partition;
    job.chain_max = q.chain_max;
    job.launcher = q.launcher;
    job.max_hours = q.max_hours;

    fs::path top;                   // where job.sbatch goes
    std::vector<fs::path> run_dirs; // one per array task
    std::optional<double> measured; // the newest checkpoint's write time
    const bool continuation = fs::is_directory(q.target);
    if (continuation) {
        // an existing run: a new chain that resumes it; the case is RUN/case.toml as it is
        top = q.target;
        if (!fs::exists(top / "case.toml"))
            throw InputError(q.target + ": not a run directory (no case.toml); submit a case "
                                        "file to start a run");
        if (!q.overrides.empty() || !q.sweeps.empty() || !q.out_dir.empty())
            throw InputError("submit " + q.target +
                             ": --set, --sweep and --out only apply to a "
                             "new run; edit " +
                             q.target + "/case.toml to change a key");
        run_dirs.push_back(top);
        measured = service::newest_checkpoint_seconds(read_file(top / "log.txt"));
        // the new chain counts its jobs from here (chain_start: jobs of the earlier chains)
        std::ifstream tsv(top / "chain.tsv");
        int lines = 0;
        for (std::string l; std::getline(tsv, l);) lines += l.empty() ? 0 : 1;
        std::ofstream(top / "chain_start") << lines << "\n";
    } else {
        top =
            q.out_dir.empty() ? fs::path("runs") / fs::path(q.target).stem() : fs::path(q.out_dir);
        auto points = service::sweep_points(q.sweeps);
        if (points.empty()) points.push_back({});
        std::vector<simulation::Case> cases;
        for (const auto& p : points) {
            auto overrides = q.overrides;
            overrides.insert(overrides.end(), p.overrides.begin(), p.overrides.end());
            cases.push_back(simulation::read_case(q.target, overrides)); // InputError: exit 2
            const fs::path dir = p.name.empty() ? top : top / p.name;
            if (has_checkpoints(dir))
                throw InputError(dir.string() +
                                 " holds the checkpoints of an earlier run: "
                                 "'pyrobed submit " +
                                 dir.string() +
                                 "' continues it, --out "
                                 "chooses another directory");
            run_dirs.push_back(dir);
        }
        for (std::size_t k = 0; k < run_dirs.size(); ++k) {
            fs::create_directories(run_dirs[k]);
            std::ofstream(run_dirs[k] / "case.toml", std::ios::trunc) << cases[k].resolved_toml;
            for (const char* old : {"chain.tsv", "chain.json", "chain_start"})
                fs::remove(run_dirs[k] / old);
        }
        if (points.size() > 1) {
            std::ofstream list(top / "sweep.txt", std::ios::trunc);
            list << "# array index, run directory (pyrobed submit --sweep)\n";
            for (std::size_t k = 0; k < points.size(); ++k)
                list << k << " " << points[k].name << "\n";
        }
        job.job_name = fs::path(q.target).stem().string();
    }
    if (continuation) job.job_name = fs::absolute(top).lexically_normal().filename().string();
    job.margin = service::signal_margin(measured);
    if (q.signal_margin_s > 0) {
        job.margin.seconds = q.signal_margin_s;
        job.margin.reason = "T = " + std::to_string(q.signal_margin_s) + " s (--signal-margin)";
    }
    for (const auto& d : run_dirs) job.run_dirs.push_back(absolute_path(d));
    job.script_path = absolute_path(top / "job.sbatch");
    job.log_dir = absolute_path(top);
    const std::string script = service::slurm_script(job); // InputError: exit 2
    {
        std::ofstream out(job.script_path, std::ios::trunc);
        out << script;
        if (!out) throw InputError(job.script_path + ": cannot write the job script");
    }
    fs::permissions(job.script_path, fs::perms::owner_exec | fs::perms::group_exec,
                    fs::perm_options::add);
    if (q.dry_run) {
        std::cout << script << "\n# dry run: written " << job.script_path << " and "
                  << run_dirs.size() << " run director" << (run_dirs.size() > 1 ? "ies" : "y")
                  << "; submit with: sbatch " << job.script_path << "\n";
        return exit_ok;
    }
    const auto [status, out] = run_command({q.sbatch, "--parsable", job.script_path});
    if (status != 0)
        throw InputError("sbatch " + job.script_path + " failed (exit " + std::to_string(status) +
                         "): " + out);
    std::string id = out.substr(0, out.find_first_of(";\n"));
    for (const auto& d : run_dirs)
        record_queued(d, run_dirs.size() > 1 ? id + "_" + std::to_string(&d - run_dirs.data()) : id,
                      q.chain_max);
    std::cout << "submitted job " << id << ": " << run_dirs.size() << " run(s) in "
              << absolute_path(top) << ", chains of at most " << q.chain_max << " job(s) each ("
              << job.margin.reason << "); follow with: pyrobed monitor "
              << absolute_path(run_dirs[0]) << "\n";
    return exit_ok;
}

} // namespace pyrobed::app
