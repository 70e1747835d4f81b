#!/usr/bin/python3
"""Job chains on a real Slurm (issue 15): a one-node Slurm on this machine
(deploy/slurm/test/local-slurm), then

1. chain: `pyrobed submit` a DEM bed with `--max-hours` short enough that the run needs at least 3
   jobs; the chain ends with exit 0 and the final checkpoint equals, bitwise (every particle
   dataset), the same segments run with mpirun on the same 2 ranks (against the uninterrupted
   run: see same_as_uninterrupted, a known engine issue); `pyrobed monitor --once` shows it.
2. signal and cancel: a chain without --max-hours; `scancel --signal=USR1 --batch` on its first
   job (what Slurm does T seconds before the time limit) is forwarded to the ranks: exit 5 and a
   next job; that one is cancelled with `scancel` mid-run (SIGTERM): the chain stops; `sbatch
   RUN/job.sbatch` resumes from the newest checkpoint that verifies and ends bitwise equal to the
   replay of its segments.
3. bad key: a run directory whose case.toml has an unknown key: the first job ends with exit 2,
   one line "pyrobed chain: exit code 2" in its log, chain.json stopped, no second job.
4. sweep: 2 x 2 points as a job array, 1 rank each: every point finishes with its own steps.

Why --max-hours and not the time limit for the stops: Slurm's --time is in whole minutes and it
sends the --signal only within its timer resolution (up to a minute early), so seconds-long jobs
stop by pyrobed's own wall-clock limit; the signal path itself is tested in 2 (the same
`scancel --signal=USR1 --batch` that Slurm's --signal=B:USR1 amounts to).

Robust on a busy 2-core machine: the per-job limit is an eighth of the uninterrupted run's
measured loop time (so >= 3 jobs unless the chain runs 2.7 x faster than the reference), every wait polls with a deadline.

usage: slurm_chain.py PYROBED LOCAL_SLURM MPIEXEC CASE WORKDIR     (exit 77: Slurm not installed)
"""
import atexit
import glob
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

pyrobed, local_slurm, mpiexec, case, work = sys.argv[1:6]
for tool in ("slurmctld", "slurmd", "munged", "sbatch"):
    if shutil.which(tool) is None:
        print(f"SKIPPED: {tool} not found (deploy/install-deps.sh --slurm)")
        sys.exit(77)

if os.geteuid() != 0:
    print("SKIPPED: the local Slurm needs root (slurmd starts jobs as their users)")
    sys.exit(77)

RANKS = 2
DEADLINE = time.time() + 780  # below the ctest TIMEOUT (900 s): stop the daemons ourselves
slurm_dir = os.path.join(work, "slurm")
env = dict(os.environ, SLURM_CONF=os.path.join(slurm_dir, "slurm.conf"),
           PYROBED_SLURM_PORT=os.environ.get("PYROBED_SLURM_PORT", "16817"))
base = ["--set", "checkpoint.every_hours=0", "--set", "output.vtk_every=0",
        "--set", "output.thermo_every=1000"]
# The run's length: about 12 s of loop on this machine, whatever its speed and load (a short
# calibration run first), so that an eighth of it per job (at least 1 s) makes a chain of several
# jobs; between 80,000 and 1.5 million steps, a multiple of 1000.
shutil.rmtree(os.path.join(work, "calibrate"), ignore_errors=True)
cal = subprocess.run([mpiexec, "--oversubscribe", "-np", str(RANKS), pyrobed, "run", case, "--out",
                      os.path.join(work, "calibrate"), "--set", "time.steps=20000"] + base,
                     capture_output=True, text=True)
if cal.returncode != 0:
    sys.exit(f"FAILED: the calibration run ({cal.returncode}): {cal.stdout}\n{cal.stderr}")
with open(os.path.join(work, "calibrate", "summary.json")) as f:
    cal_loop = max(json.load(f)["loop_seconds"], 1e-3)
STEPS = int(min(max(12.0 * 20000 / cal_loop, 80000), 1.5e6)) // 1000 * 1000
print(f"calibration: 20000 steps in {cal_loop:.2f} s of loop: the runs take {STEPS} steps",
      flush=True)
common = base + ["--set", f"time.steps={STEPS}"]
fails = []


def check(ok, what):
    print(("ok      " if ok else "FAILED  ") + what, flush=True)
    if not ok:
        fails.append(what)


def sh(cmd, **kw):
    return subprocess.run(cmd, env=env, capture_output=True, text=True, **kw)


def stop_slurm():
    out = sh([local_slurm, "stop", slurm_dir])
    print(out.stderr.strip(), flush=True)


def wait_for(what, cond, timeout):
    end = min(time.time() + timeout, DEADLINE)
    while time.time() < end:
        v = cond()
        if v:
            return v
        time.sleep(0.25)
    print(f"timed out waiting for {what}", flush=True)
    return None


def status_chain(run, exit_code):
    """The chain's end line in RUN/live/status.json, once the job script has written it."""
    try:
        with open(os.path.join(run, "live", "status.json")) as f:
            st = json.load(f)
    except (OSError, ValueError):
        return None
    ch = st.get("chain")
    return ch if ch and ch.get("last_exit_code") == exit_code and st.get("version") == 1 else None


def chain(run):
    try:
        with open(os.path.join(run, "chain.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def chain_ended(run):
    c = chain(run)
    return c if c and c["state"] in ("finished", "stopped", "chain_max") else None


def submit(args):
    out = sh([pyrobed, "submit"] + args)
    print(out.stdout.strip(), out.stderr.strip(), flush=True)
    m = re.search(r"submitted job (\d+)", out.stdout)
    return m.group(1) if m else None


def particles(path):
    with h5py.File(path, "r") as f:
        out = {}
        f["particles"].visititems(
            lambda n, d: out.__setitem__(n, d[()]) if isinstance(d, h5py.Dataset) else None)
        return out


def final_ckpt(run):
    return os.path.join(run, "checkpoints", f"checkpoint_{STEPS:012d}.h5")


def datasets_differ(a, b):
    pa, pb = particles(a), particles(b)
    return len(pa), [n for n in pa if n not in pb or not np.array_equal(pa[n], pb[n])]


def resume_steps(run):
    with open(os.path.join(run, "log.txt")) as f:
        return [int(s) for s in re.findall(r"resume: from \S+ \(step (\d+)\)", f.read())]


def replay(run, name):
    """The chain's segments again without Slurm: mpirun run to the first resume step, resume to
    the next, ..., to STEPS (the same ranks, the same split steps, read from RUN/log.txt)."""
    d = os.path.join(work, name)
    ends = resume_steps(run) + [STEPS]
    for k, end in enumerate(ends):
        args = (["run", case, "--out", d] + base if k == 0 else ["resume", d]) + \
            ["--set", f"time.steps={end}"]
        out = sh([mpiexec, "--oversubscribe", "-np", str(RANKS), pyrobed] + args)
        if out.returncode != 0:
            return None, ends
    return d, ends


def same_as_uninterrupted(run, what):
    """The chain's final checkpoint against the uninterrupted run, bitwise (the jobs stop at
    arbitrary steps; the resume continues exactly: docs/long-runs.md), and against the same
    stops and resumes replayed with mpirun (what Slurm adds: the jobs, the signals, srun)."""
    n, differ = datasets_differ(final_ckpt(reference), final_ckpt(run))
    print(f"{what}: against the uninterrupted run {n} particle datasets, differ: {differ}",
          flush=True)
    if STRICT:
        check(n >= 5 and not differ, f"{what}: bitwise equal to the uninterrupted run")
    d, ends = replay(run, os.path.basename(run) + "_replay")
    check(d is not None, f"{what}: replayed with mpirun, segments ending at {ends}")
    if d is not None:
        n, differ = datasets_differ(final_ckpt(d), final_ckpt(run))
        check(n >= 5 and not differ and len(ends) >= 2,
              f"{what}: {n} particle datasets at step {STEPS} bitwise equal to the replay of "
              f"its {len(ends)} segments (differ: {differ})")


STRICT = True

# daemons left by an earlier attempt that was killed (ctest's timeout): stop them by their pids
# before their directory goes
if os.path.isdir(slurm_dir):
    stop_slurm()
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
# a start that fails stops what it started (local-slurm's trap); a test that fails or is
# interrupted stops the daemons here
atexit.register(stop_slurm)
signal.signal(signal.SIGTERM, lambda *_: sys.exit(1))
start = sh([local_slurm, "start", slurm_dir], timeout=120)
print(start.stderr.strip(), flush=True)
if start.returncode != 0:
    sys.exit(f"FAILED: local-slurm start ({start.returncode})")

# the uninterrupted reference, same ranks
reference = os.path.join(work, "reference")
t0 = time.time()
ref = sh([mpiexec, "--oversubscribe", "-np", str(RANKS), pyrobed, "run", case, "--out", reference]
         + common)
if ref.returncode != 0:
    sys.exit(f"FAILED: the reference run ({ref.returncode}): {ref.stdout}\n{ref.stderr}")
with open(os.path.join(reference, "summary.json")) as f:
    loop_s = json.load(f)["loop_seconds"]
print(f"reference: {STEPS} steps on {RANKS} ranks, loop {loop_s:.1f} s, "
      f"{time.time() - t0:.1f} s in all", flush=True)

# 1. a chain of >= 3 jobs stopped by --max-hours: 0.99 H = an eighth of the reference's loop
# time (about 8 jobs; on this busy 2-core machine one run went 2.3 x faster than the reference
# just before it, so a quarter gave only 2)
run1 = os.path.join(work, "chain")
max_hours = max(loop_s / 8, 1.0) / 0.99 / 3600
job = submit([case, "--ranks", str(RANKS), "--time", "00:05:00", "--chain-max", "30",
              "--max-hours", f"{max_hours:.6g}", "--out", run1] + common)
check(job is not None, "submit printed the job id")
c = wait_for("the chain", lambda: chain_ended(run1), 400)
jobs = c["jobs"] if c else []
check(c is not None and c["state"] == "finished" and c["last_exit_code"] == 0,
      f"the chain finished: {c and c['state']}, {len(jobs)} jobs, exit codes "
      f"{[j['exit_code'] for j in jobs]}")
st = wait_for("the chain line in live/status.json", lambda: status_chain(run1, 0), 30)
check(st is not None and st["state"] == "finished" and "particles" in json.load(
      open(os.path.join(run1, "live", "status.json"))),
      f"live/status.json keeps the run's status and has the chain's end: {st}")
check(len(jobs) >= 3 and all(j["exit_code"] == 5 for j in jobs[:-1]),
      f"at least 3 jobs, each but the last stopped with a checkpoint (exit 5): {len(jobs)}")
check(bool(jobs) and jobs[0]["command"] == "run" and
      all(j["command"] == "resume" for j in jobs[1:]), "the first job runs, the others resume")
if c and c["state"] == "finished":
    same_as_uninterrupted(run1, "chain")
mon = sh([pyrobed, "monitor", "--once", run1])
check(mon.returncode == 0 and f"job chain: finished, {len(jobs)} job(s)" in mon.stdout and
      all(f"job {j['job_id']}" in mon.stdout for j in jobs),
      "pyrobed monitor --once shows the chain and its jobs")
logs = sorted(glob.glob(os.path.join(run1, "slurm-*.out")))
check(len(logs) == len(jobs), f"one Slurm log per job ({len(logs)})")
if logs:
    print("--- the first job's log, chain lines:")
    with open(logs[0]) as f:
        print("".join(l for l in f if l.startswith("pyrobed chain") or "stop requested" in l))

# 2. the time-limit signal by hand, then scancel, then a resubmission
run2 = os.path.join(work, "cancel")
job = submit([case, "--ranks", str(RANKS), "--time", "00:05:00", "--chain-max", "5",
              "--out", run2] + common + ["--set", "checkpoint.every_steps=4000"])
ckpts = lambda: sorted(glob.glob(os.path.join(run2, "checkpoints", "checkpoint_*.h5")))
wait_for("a first checkpoint", lambda: len(ckpts()) >= 1, 120)
sh(["scancel", "--signal=USR1", "--batch", job])
c = wait_for("the second job", lambda: (lambda c: c if c and len(c["jobs"]) >= 2 else None)(
    chain(run2)), 120)
check(c is not None and c["jobs"][0]["exit_code"] == 5 and c["jobs"][1]["command"] == "resume",
      "SIGUSR1 to the batch shell: forwarded, exit 5, the next job resumes")
with open(glob.glob(os.path.join(run2, f"slurm-{job}.out"))[0]) as f:
    check("forwarding SIGUSR1 to the launcher" in f.read(), "the job log names the forwarding")
second = c["jobs"][1]["job_id"] if c else ""
# (the newest checkpoint's name, not their count: the rotation keeps checkpoint.keep of them)
newest_before = ckpts()[-1] if ckpts() else ""
wait_for("a checkpoint of the second job",
         lambda: bool(ckpts()) and ckpts()[-1] != newest_before, 120)
sh(["scancel", second])
c = wait_for("the cancelled chain", lambda: chain_ended(run2), 120)
check(c is not None and c["state"] == "stopped" and len(c["jobs"]) == 2,
      f"scancel stops the chain: {c and c['state']}: {c and c['message']}")
wait_for("the cancelled job to leave the queue",
         lambda: sh(["squeue", "-h", "-j", second]).stdout.strip() == "", 60)
newest = os.path.basename(ckpts()[-1])
resub = sh(["sbatch", "--parsable", os.path.join(run2, "job.sbatch")])
check(resub.returncode == 0, f"resubmitted: sbatch RUN/job.sbatch -> {resub.stdout.strip()}")
c = wait_for("the resubmitted chain", lambda: (lambda c: c if c and c["state"] in (
    "finished", "stopped", "chain_max") and len(c["jobs"]) >= 3 else None)(chain(run2)), 300)
check(c is not None and c["state"] == "finished", f"the resubmission finished the run: "
      f"{c and c['state']}")
with open(os.path.join(run2, "log.txt")) as f:
    resumed = re.findall(r"resume: from \S+/(checkpoint_\d+\.h5)", f.read())
check(bool(resumed) and resumed[-1] == newest,
      f"the resubmission resumed from the newest checkpoint {newest}: {resumed[-1:]}")
if c and c["state"] == "finished":
    same_as_uninterrupted(run2, "signal, scancel and resubmission")

# 3. an unknown key in the run's case: exit 2 at once, the chain ends after one job
run3 = os.path.join(work, "bad_key")
dry = sh([pyrobed, "submit", case, "--ranks", "1", "--time", "00:05:00", "--out", run3,
          "--dry-run"] + common)
check(dry.returncode == 0 and "#SBATCH --signal=B:USR1@120" in dry.stdout,
      "--dry-run prints the script")
with open(os.path.join(run3, "case.toml")) as f:
    text = f.read()
with open(os.path.join(run3, "case.toml"), "w") as f:
    f.write(text.replace("[time]\n", "[time]\nstepz = 10\n", 1))
bad = sh(["sbatch", "--parsable", os.path.join(run3, "job.sbatch")])
bad_id = bad.stdout.strip().split(";")[0]
c = wait_for("the bad-key job", lambda: chain_ended(run3), 120)
check(c is not None and c["state"] == "stopped" and c["last_exit_code"] == 2 and
      len(c["jobs"]) == 1, f"exit code 2 ends the chain at once: {c}")
log3 = glob.glob(os.path.join(run3, f"slurm-{bad_id}.out"))
text3 = open(log3[0]).read() if log3 else ""
check(text3.count("pyrobed chain: exit code 2, input error") == 1 and "stepz" in text3,
      "one chain line for exit code 2 in the job log, and pyrobed's message names the key")
st = wait_for("the chain line in live/status.json", lambda: status_chain(run3, 2), 30)
check(st is not None and st["state"] == "stopped" and "exit code 2, input error" in st["message"],
      f"live/status.json has the chain's end: {st}")

# 4. a 2 x 2 sweep as a job array
run4 = os.path.join(work, "sweep")
sweep_steps = (2000, 3000)
job = submit([case, "--ranks", "1", "--time", "00:05:00", "--out", run4,
              "--sweep", "time.steps=" + ",".join(map(str, sweep_steps)),
              "--sweep", "neighbor.skin_m=1e-4,1.5e-4"] + base)
points = [f"time.steps={s},neighbor.skin_m={k}" for s in sweep_steps for k in ("1e-4", "1.5e-4")]
ended = wait_for("the sweep", lambda: all(chain_ended(os.path.join(run4, p)) for p in points), 300)
for p in points:
    c = chain(os.path.join(run4, p))
    steps = int(p.split(",")[0].split("=")[1])
    ok = c is not None and c["state"] == "finished" and os.path.exists(os.path.join(
        run4, p, "checkpoints", f"checkpoint_{steps:012d}.h5"))
    check(ok, f"sweep point {p}: {c and c['state']}")

print(f"{len(fails)} failed: {fails}" if fails else "all passed")
sys.exit(1 if fails else 0)
