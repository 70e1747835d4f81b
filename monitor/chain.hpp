#pragma once
// A Slurm job chain's record, RUN/chain.json (written by the batch script of `pyrobed submit`,
// service/slurm_script.hpp; docs/cluster.md), and its lines in `pyrobed monitor RUN`.
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace pyrobed::monitor {

struct ChainJob {
    std::string job_id;
    std::string start, end;       // UTC, ISO 8601; end empty while the job runs
    std::optional<int> exit_code; // none while the job runs
    std::string command;          // "run" or "resume"
};

struct ChainRecord {
    std::string state; // queued, running, resubmitted, finished, stopped, chain_max
    std::optional<int> last_exit_code;
    std::string message;
    std::string current_job, next_job; // Slurm job ids; empty: none
    int chain_max = 0;
    std::vector<ChainJob> jobs; // oldest first
};

/// RUN/chain.json
std::string chain_path(const std::string& run_dir);

/// The record in `path`; std::nullopt if the file does not exist. InputError naming the file if
/// it is not a chain record.
std::optional<ChainRecord> read_chain(const std::string& path);

/// Writes the record as JSON to PATH.tmp and renames it over PATH.
void write_chain(const std::string& path, const ChainRecord& chain);

/// The queue state of a job ("PENDING", "RUNNING", ...) from `squeue -h -j ID -o %T`; empty if
/// squeue is missing or no longer knows the job.
std::string squeue_state(const std::string& job_id);

/// The monitor's chain lines: state and message, the jobs (id, command, start, end, exit code)
/// and, through `queue_state` (squeue_state by default; empty answers are left out), the queue
/// state of the current and the next job.
std::string render_chain(const ChainRecord& chain,
                         const std::function<std::string(const std::string&)>& queue_state);

} // namespace pyrobed::monitor
