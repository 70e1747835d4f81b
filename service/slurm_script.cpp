// The sbatch script of `pyrobed submit` (slurm_script.hpp, docs/cluster.md).
#include "service/slurm_script.hpp"

#include "base/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <regex>
#include <set>
#include <sstream>

namespace pyrobed::service {

namespace {

/// 'text' for bash: single quotes, an embedded ' as '\''.
std::string shell_quote(const std::string& text) {
    std::string out = "'";
    for (const char ch : text) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return out + "'";
}

std::string fmt_seconds(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", s);
    return buf;
}

} // namespace

SignalMargin signal_margin(std::optional<double> checkpoint_write_seconds) {
    SignalMargin m;
    if (!checkpoint_write_seconds || !std::isfinite(*checkpoint_write_seconds) ||
        *checkpoint_write_seconds < 0.0) {
        m.seconds = 120;
        m.reason = "T = 120 s: the default, no checkpoint of this run has been measured yet";
        return m;
    }
    // the stop waits for the step in flight, then writes one checkpoint: twice the measured
    // write (a busier file system) plus one minute for the step and the launcher's shutdown
    const double t = 2.0 * *checkpoint_write_seconds + 60.0;
    m.seconds = std::max(60, static_cast<int>(std::ceil(t)));
    m.reason = "T = 2 x " + fmt_seconds(*checkpoint_write_seconds) +
               " s (the newest checkpoint's write time, log.txt) + 60 s, at least 60 s";
    return m;
}

std::optional<double> newest_checkpoint_seconds(const std::string& log_text) {
    // "checkpoint (every N steps): PATH, 3.4 MB in 0.031 s" (run_service.cpp)
    static const std::regex line(
        R"(checkpoint \([^)]*\): [^\n]*, [0-9.eE+-]+ MB in ([0-9.eE+-]+) s)");
    std::optional<double> newest;
    for (auto it = std::sregex_iterator(log_text.begin(), log_text.end(), line);
         it != std::sregex_iterator(); ++it) {
        try {
            newest = std::stod((*it)[1].str());
        } catch (const std::exception&) {
        }
    }
    return newest;
}

long time_limit_seconds(const std::string& time_limit) {
    static const std::regex hms(R"(^(?:(\d+)-)?(\d+):(\d{1,2}):(\d{1,2})$)");
    static const std::regex ms(R"(^(\d+):(\d{1,2})$)");
    static const std::regex dh(R"(^(\d+)-(\d+)$)");
    std::smatch m;
    long s = -1;
    if (std::regex_match(time_limit, m, hms)) {
        const long d = m[1].matched ? std::stol(m[1]) : 0;
        s = ((d * 24 + std::stol(m[2])) * 60 + std::stol(m[3])) * 60 + std::stol(m[4]);
    } else if (std::regex_match(time_limit, m, ms)) {
        s = std::stol(m[1]) * 60 + std::stol(m[2]);
    } else if (std::regex_match(time_limit, m, dh)) {
        s = (std::stol(m[1]) * 24 + std::stol(m[2])) * 3600;
    }
    if (s <= 0)
        throw InputError("--time " + time_limit +
                         ": not a positive Slurm time limit; allowed forms HH:MM:SS, MM:SS, "
                         "D-HH:MM:SS, D-HH (e.g. 24:00:00 or 1-00:00:00)");
    return s;
}

std::vector<SweepPoint> sweep_points(const std::vector<std::string>& specs) {
    std::vector<SweepPoint> points;
    if (specs.empty()) return points;
    points.push_back({});
    std::set<std::string> keys;
    for (const auto& spec : specs) {
        const auto eq = spec.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
            throw InputError("--sweep " + spec +
                             ": expected key=v1,v2,... (e.g. --sweep "
                             "chemistry.shrinkage.pattern=1,2,3,4)");
        const std::string key = spec.substr(0, eq);
        if (!keys.insert(key).second)
            throw InputError("--sweep " + spec + ": the key '" + key + "' is swept twice");
        std::vector<std::string> values;
        std::istringstream in(spec.substr(eq + 1));
        for (std::string v; std::getline(in, v, ',');) {
            if (v.empty())
                throw InputError("--sweep " + spec +
                                 ": an empty value in the list (values are "
                                 "separated by ',', so array values cannot be swept)");
            values.push_back(v);
        }
        if (spec.back() == ',')
            throw InputError("--sweep " + spec + ": an empty value at the end of the list");
        std::vector<SweepPoint> next;
        for (const auto& p : points)
            for (const auto& v : values) {
                SweepPoint q = p;
                q.overrides.push_back(key + "=" + v);
                std::string part = key + "=" + v;
                std::replace(part.begin(), part.end(), '/', '_');
                q.name += (q.name.empty() ? "" : ",") + part;
                next.push_back(std::move(q));
            }
        points = std::move(next);
    }
    return points;
}

std::string slurm_script(const SlurmJob& job) {
    if (job.ranks < 1)
        throw InputError("--ranks " + std::to_string(job.ranks) + ": at least 1 simulation rank");
    if (job.analysis_ranks < 0)
        throw InputError("--analysis-ranks " + std::to_string(job.analysis_ranks) +
                         ": must be 0 or more");
    if (job.chain_max < 1)
        throw InputError("--chain-max " + std::to_string(job.chain_max) +
                         ": at least 1 job per chain");
    if (job.launcher != "srun" && job.launcher != "mpirun")
        throw InputError("--launcher " + job.launcher + ": allowed srun, mpirun");
    if (job.run_dirs.empty()) throw InputError("submit: no run directory");
    const long limit = time_limit_seconds(job.time_limit);
    if (limit <= job.margin.seconds)
        throw InputError("--time " + job.time_limit + " (" + std::to_string(limit) +
                         " s) is not longer than the stop signal's margin of " +
                         std::to_string(job.margin.seconds) + " s (" + job.margin.reason +
                         "): ask for more time");
    const bool array = job.run_dirs.size() > 1;
    const int tasks = job.ranks + job.analysis_ranks;

    std::ostringstream s;
    s << "#!/bin/bash\n"
      << "# pyrobed job chain, written by `pyrobed submit` (docs/cluster.md). Each job runs or\n"
      << "# resumes the run, stops with a checkpoint when Slurm signals the end of its time\n"
      << "# (exit code 5) and then submits the next job; the record: RUN/chain.json.\n"
      << "# Resubmit by hand (after fixing what stopped a chain): sbatch "
      << (array ? "--array=I " : "") << job.script_path << "\n";
    s << "#SBATCH --job-name=" << job.job_name << "\n";
    s << "#SBATCH --ntasks=" << tasks << "\n";
    s << "#SBATCH --time=" << job.time_limit << "\n";
    if (!job.partition.empty()) s << "#SBATCH --partition=" << job.partition << "\n";
    s << "#SBATCH --output=" << job.log_dir << (array ? "/slurm-%A_%a.out" : "/slurm-%j.out")
      << "\n";
    if (array) s << "#SBATCH --array=0-" << job.run_dirs.size() - 1 << "\n";
    s << "# signal margin " << job.margin.reason << "\n";
    s << "#SBATCH --signal=B:USR1@" << job.margin.seconds << "\n";
    s << "set -u\n";
    s << "pyrobed=" << shell_quote(job.pyrobed) << "\n";
    s << "script=" << shell_quote(job.script_path) << "\n";
    s << "run_dirs=(";
    for (std::size_t k = 0; k < job.run_dirs.size(); ++k)
        s << (k ? " " : "") << shell_quote(job.run_dirs[k]);
    s << ")\n";
    s << "chain_max=" << job.chain_max << "\n";
    s << "analysis_ranks=" << job.analysis_ranks << "\n";
    s << "max_hours=" << (job.max_hours > 0 ? fmt_seconds(job.max_hours) : "") << "\n";
    if (job.launcher == "srun")
        s << "launch=(srun --kill-on-bad-exit=1) # the site's MpiDefault (e.g. pmix) applies\n";
    else
        s << "launch=(mpirun -np \"$SLURM_NTASKS\") # Open MPI reads the Slurm allocation\n";
    s << R"BASH(
task=${SLURM_ARRAY_TASK_ID:-0}
run_dir=${run_dirs[$task]}
job_id=${SLURM_JOB_ID:-none}
chain_tsv=$run_dir/chain.tsv # one line per ended job: id, start, end, exit code, command
now() { date -u +%Y-%m-%dT%H:%M:%SZ; }
json_text() { local t=${1//\\/\\\\}; printf '%s' "${t//\"/\\\"}"; }

# RUN/chain.json from chain.tsv plus this job while it runs; replaced atomically
write_chain() { # STATE LAST_EXIT_CODE MESSAGE NEXT_JOB
  local entries="" sep="" id start end code what
  if [[ -s $chain_tsv ]]; then
    while IFS=$'\t' read -r id start end code what; do
      entries+="$sep{\"job_id\": \"$id\", \"start\": \"$start\", \"end\": \"$end\", \"exit_code\": $code, \"command\": \"$what\"}"
      sep=", "
    done <"$chain_tsv"
  fi
  if [[ $1 == running ]]; then
    entries+="$sep{\"job_id\": \"$job_id\", \"start\": \"$started\", \"end\": \"\", \"exit_code\": null, \"command\": \"$command_name\"}"
  fi
  printf '{"state": "%s", "last_exit_code": %s, "message": "%s", "current_job": "%s", "next_job": "%s", "chain_max": %d, "jobs": [%s]}\n' \
    "$1" "$2" "$(json_text "$3")" "$job_id" "$4" "$chain_max" "$entries" >"$run_dir/chain.json.tmp" &&
    mv -f "$run_dir/chain.json.tmp" "$run_dir/chain.json"
}

started=$(now)
# jobs of this chain: the lines of chain.tsv after those of earlier chains (RUN/chain_start,
# written when `pyrobed submit RUN` starts a new chain for an existing run)
chain_start=0
[[ -s $run_dir/chain_start ]] && chain_start=$(<"$run_dir/chain_start")
job_number=1
[[ -s $chain_tsv ]] && job_number=$(( $(wc -l <"$chain_tsv") - chain_start + 1 ))
if compgen -G "$run_dir/checkpoints/checkpoint_*.h5" >/dev/null; then
  command_name=resume; args=(resume "$run_dir")
else
  command_name=run; args=(run "$run_dir/case.toml" --out "$run_dir")
fi
args+=(--analysis-ranks "$analysis_ranks")
[[ -n $max_hours ]] && args+=(--max-hours "$max_hours")
echo "pyrobed chain: job $job_id, number $job_number of at most $chain_max, on $(hostname) at $started: ${launch[*]} $pyrobed ${args[*]}"
write_chain running null "job $job_id (number $job_number) running: pyrobed $command_name" ""

# Slurm signals this shell (--signal=B:USR1@T; SIGTERM at the time limit): forward SIGUSR1 to
# the launcher, which passes it to every rank (a checkpoint, then exit code 5). A trap runs only
# while the shell waits, so the launcher runs in the background.
# SIGTERM alone (scancel, preemption) stops the chain after the checkpoint: no next job.
child=""
got_usr1=0
got_term=0
forward() {
  echo "pyrobed chain: $1 at $(now): forwarding SIGUSR1 to the launcher (pid ${child:-none yet})"
  [[ -n $child ]] && kill -USR1 "$child" 2>/dev/null
}
trap 'got_usr1=1; forward SIGUSR1' USR1
trap 'got_term=1; forward SIGTERM' TERM
"${launch[@]}" "$pyrobed" "${args[@]}" &
child=$!
# a trapped signal ends `wait` early (status > 128) while the launcher still runs: wait again;
# the last `wait` returns the launcher's own exit status
while kill -0 "$child" 2>/dev/null; do wait "$child"; done
wait "$child"
rc=$?
trap - USR1 TERM
printf '%s\t%s\t%s\t%s\t%s\n' "$job_id" "$started" "$(now)" "$rc" "$command_name" >>"$chain_tsv"

next=""
again="sbatch $script"
[[ -n ${SLURM_ARRAY_TASK_ID:-} ]] && again="sbatch --array=$task $script"
case $rc in
  0) state=finished
     message="finished (exit code 0) after $job_number job(s)" ;;
  5) if (( got_term == 1 && got_usr1 == 0 )); then
       state=stopped
       message="stopped with a checkpoint (exit code 5) on SIGTERM without the time-limit signal (scancel or preemption): no next job; continue with '$again'"
     elif (( job_number >= chain_max )); then
       state=chain_max
       message="stopped with a checkpoint (exit code 5); the chain has reached --chain-max = $chain_max jobs: a new chain with 'pyrobed submit $run_dir --ranks ... --time ...'"
     else
       array_opt=()
       [[ -n ${SLURM_ARRAY_TASK_ID:-} ]] && array_opt=(--array="$task")
       if out=$(sbatch --parsable --dependency=afterany:"$job_id" "${array_opt[@]}" \
                  --output="$run_dir/slurm-%j.out" "$script" 2>&1); then
         next=${out%%;*}
         state=resubmitted
         message="stopped with a checkpoint (exit code 5) after job $job_number of at most $chain_max; the next job $next resumes it"
       else
         state=stopped
         message="stopped with a checkpoint (exit code 5), but sbatch failed to submit the next job: $out; continue with '$again'"
       fi
     fi ;;
  2) state=stopped
     message="exit code 2, input error (case file, --set, particle file, or no checkpoint that verifies): the chain ends; see $run_dir/log.txt and this job's log, fix it, then '$again'" ;;
  3) state=stopped
     message="exit code 3, numerical failure (an emergency checkpoint is in $run_dir/checkpoints): the chain ends; see $run_dir/log.txt for the particle, step and remedy" ;;
  4) state=stopped
     message="exit code 4, internal error (a bug; please report it with the case file): the chain ends" ;;
  6) state=stopped
     message="exit code 6, a checkpoint could not be written or read (disk full, quota, permissions): the chain ends; free space, then '$again'" ;;
  *) state=stopped
     message="exit code $rc (killed: the time limit passed before a checkpoint, scancel, or a node failure?): the chain ends; '$again' resumes from the newest checkpoint that verifies" ;;
esac
echo "pyrobed chain: $message"
write_chain "$state" "$rc" "$message" "$next"
# and the same line in RUN/live/status.json ("chain": state, exit code, message), which the
# run's status writer made (or a minimal status file when the run never started); python3's
# json module, replaced atomically; a node without python3 keeps chain.json only
mkdir -p "$run_dir/live"
python3 - "$run_dir/live/status.json" "$state" "$rc" "$message" "$next" <<'PY' || true
import json, os, sys
path, state, code, message, next_job = sys.argv[1:6]
try:
    with open(path) as f:
        status = json.load(f)
except (OSError, ValueError):
    status = {"version": 1}
status["chain"] = {"state": state, "last_exit_code": int(code), "message": message,
                   "next_job": next_job}
with open(path + ".chain.tmp", "w") as f:
    json.dump(status, f, indent=1)
    f.write("\n")
os.replace(path + ".chain.tmp", path)
PY
exit "$rc"
)BASH";
    return s.str();
}

} // namespace pyrobed::service
