#pragma once
// The sbatch script of `pyrobed submit` (docs/cluster.md): a checkpoint-and-resubmit chain for
// runs longer than a queue's time limit, and parameter sweeps as job arrays. Pure text
// generation and parsing, no Slurm calls: app/submit.cpp writes the files and runs sbatch.
#include <optional>
#include <string>
#include <vector>

namespace pyrobed::service {

/// The signal margin T of `#SBATCH --signal=B:USR1@T`: how long before the time limit Slurm
/// signals the batch shell, which forwards SIGUSR1 to pyrobed (the step finishes, a checkpoint is
/// written, exit code 5). T = 2 x the newest checkpoint's write time + 60 s (the step in flight,
/// file-system jitter), at least 60 s; without a measured write time the default 120 s.
struct SignalMargin {
    int seconds = 120;
    std::string reason; // the comment in the script, e.g. "T = 2 x 3.1 s ... + 60 s"
};
SignalMargin signal_margin(std::optional<double> checkpoint_write_seconds);

/// The write time [s] of the newest checkpoint in a run's log.txt (the last line
/// "checkpoint (...): PATH, X MB in Y s"), if any.
std::optional<double> newest_checkpoint_seconds(const std::string& log_text);

/// Seconds of a Slurm time limit "HH:MM:SS", "MM:SS", "D-HH:MM:SS" or "D-HH" (the forms of
/// sbatch --time that pyrobed accepts); InputError naming the value and the allowed forms.
long time_limit_seconds(const std::string& time_limit);

/// One point of a sweep: its overrides ("key=value", in the order of the --sweep options) and
/// its run directory name, the overrides joined by ',' (e.g. "gas.inlet_velocity_m_s=0.2,
/// chemistry.shrinkage.pattern=1"; '/' in a value becomes '_').
struct SweepPoint {
    std::vector<std::string> overrides;
    std::string name;
};

/// The Cartesian product of sweep specifications "key=v1,v2,..." (the first varies slowest).
/// InputError for a specification without '=', an empty key or an empty value, or the same key
/// twice. No specification: no points.
std::vector<SweepPoint> sweep_points(const std::vector<std::string>& specs);

/// What the script runs. Paths are used as given (app/submit.cpp makes them absolute).
struct SlurmJob {
    std::string pyrobed;                // the pyrobed binary
    std::string script_path;            // where the script is written (it resubmits itself)
    std::vector<std::string> run_dirs;  // one run directory; a sweep: one per array task
    std::string log_dir;                // where Slurm writes slurm-%j.out (the first jobs)
    std::string job_name = "pyrobed";   //
    int ranks = 1;                      // simulation ranks P
    int analysis_ranks = 0;             // K: --ntasks = P + K
    std::string time_limit = "1:00:00"; // sbatch --time
    std::string partition;              // empty: the cluster's default
    int chain_max = 20;                 // jobs per run directory, the first included
    std::string launcher = "srun";      // "srun" or "mpirun"
    double max_hours = 0;               // passed to run/resume as --max-hours (0: none)
    SignalMargin margin;
};

/// The bash batch script (docs/cluster.md, "The job script"). Each job: `pyrobed run
/// RUN/case.toml --out RUN` when RUN has no checkpoint yet, else `pyrobed resume RUN`, started in
/// the background under the launcher; SIGUSR1 and SIGTERM to the batch shell are forwarded to
/// the launcher as SIGUSR1 and the shell waits again. Exit code 5: the next job is submitted
/// with --dependency=afterany on this one (same array index), up to chain_max jobs; 0: finished;
/// anything else ends the chain. Every job appends to RUN/chain.tsv and rewrites
/// RUN/chain.json (state, last_exit_code, message, jobs) and prints one line "pyrobed chain:
/// ..." for its outcome. InputError for ranks < 1, analysis_ranks < 0, chain_max < 1, another
/// launcher, no run directory, or a time limit not longer than the signal margin.
std::string slurm_script(const SlurmJob& job);

} // namespace pyrobed::service
