#pragma once
// `pyrobed submit`: a run (or a sweep of runs) as a Slurm job chain (docs/cluster.md).
#include <string>
#include <vector>

namespace pyrobed::app {

struct SubmitRequest {
    std::string target;  // a case file, or an existing run directory to continue
    std::string out_dir; // run directory (default runs/<case name>); a sweep's parent directory
    std::vector<std::string> overrides; // --set key=value
    std::vector<std::string> sweeps;    // --sweep key=v1,v2,...
    int ranks = 1;                      // simulation ranks P
    int analysis_ranks = 0;             // K
    std::string time_limit;             // sbatch --time
    std::string partition;
    int chain_max = 20;
    std::string launcher = "srun";
    double max_hours = 0;    // --max-hours for every job (0: none)
    int signal_margin_s = 0; // > 0: T of --signal=B:USR1@T, instead of the measured one
    bool dry_run = false;    // write the run directories and the script, print, no sbatch
    std::string sbatch = "sbatch";
};

/// Keeps a copy of the process environment; call it first in main(), before MPI_Init, which adds
/// the variables of an MPI singleton (PMIX_*, OMPI_MCA_ess, ...): sbatch passes the environment
/// on to the job, where they would mislead srun and mpirun, so sbatch gets this copy.
void remember_environment();

/// Writes the run directory (RUN/case.toml, the case with every default and --set applied; one
/// per sweep point) and RUN/job.sbatch, then submits it with sbatch (dry run: prints it).
/// Returns the exit code (0; 2 for an input error, which throws InputError).
int cmd_submit(const SubmitRequest& request);

} // namespace pyrobed::app
