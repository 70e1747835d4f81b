#!/usr/bin/python3
"""Crash safety of whole runs: SIGKILL a running `pyrobed run` at a random moment, then resume.

Each trial starts a long run with frequent checkpoints, as 1 process, as `mpirun -np 2` or as
`mpirun -np 3 ... --analysis-ranks 1` (cycling), and kills it with SIGKILL after a random
(seeded) delay. Under mpirun every process of the job's session is killed: mpirun itself and
each rank (Open MPI puts every rank in a process group of its own, so os.killpg of mpirun's
group alone would leave the ranks running and writing checkpoints). Then:

  (a) every checkpoint_*.h5 (final name, not .tmp) passes `pyrobed inspect` (exit 0);
      no process of the killed job survives; the newest checkpoint the run logged exists.
  (b) if a checkpoint had been committed, `pyrobed resume RUN --set time.steps=<newest + 300>`
      (same launcher) exits 0, logs "resume: from <newest file> (step <newest>)" and writes a
      final checkpoint that verifies; if none had been committed, resume exits 2 and says
      "no checkpoint that verifies".
  (c) every 4th trial first truncates the newest checkpoint to half its size: resume must log
      "resume: skipped <it>: <reason>" and continue from the previous one (or, if it was the
      only one, exit 2 with "no checkpoint that verifies").

  (d) one deterministic probe per launcher: a run killed after writing its run directory but
      before any checkpoint (checkpoints off): resume exits 2, "no checkpoint that verifies",
      within 6 s.
A trial killed before the run directory (case.toml) was written expects resume to refuse it
(exit 1 "Directory does not exist" or 2 "not a run directory").

One summary line per trial, totals at the end; exit code 1 on any failure.

usage: crash_resume.py PYROBED MPIEXEC WORKDIR CASE [TRIALS=24] [SEED=1]
                       [--every-steps 200] [--max-delay 0.6] [--keep]
"""
import argparse
import glob
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time

ap = argparse.ArgumentParser()
ap.add_argument("pyrobed")
ap.add_argument("mpiexec")
ap.add_argument("workdir")
ap.add_argument("case")
ap.add_argument("trials", nargs="?", type=int, default=24)
ap.add_argument("seed", nargs="?", type=int, default=1)
ap.add_argument("--every-steps", type=int, default=200, help="checkpoint.every_steps of the runs")
ap.add_argument("--max-delay", type=float, default=0.6,
                help="kill delays are uniform in [0, max] s after start (+0.3 s under mpirun)")
ap.add_argument("--keep", action="store_true", help="keep the run directories")
a = ap.parse_args()

env = dict(os.environ)
if os.geteuid() == 0:
    env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
env.setdefault("OMPI_MCA_rmaps_base_oversubscribe", "1")
env.setdefault("OMPI_MCA_mpi_yield_when_idle", "1")

shutil.rmtree(a.workdir, ignore_errors=True)
os.makedirs(a.workdir)
# a private copy of the binary: a rebuild in the tree while the trials run must not break them
snapshot = os.path.join(a.workdir, "pyrobed")
shutil.copy2(a.pyrobed, snapshot)
a.pyrobed = snapshot
rng = random.Random(a.seed)
MODES = [("np1", None, 0), ("np2", 2, 0), ("np3k1", 3, 1)]
STEP_RE = re.compile(r"checkpoint_(\d{12})\.h5$")
RESUME_EXTRA = 300
QUICK = 6  # s allowed for a resume that should refuse at once


def launcher(nranks, k, args):
    if nranks is None:
        return [a.pyrobed] + args
    return [a.mpiexec, "--oversubscribe", "-np", str(nranks), a.pyrobed] + args + \
        ["--analysis-ranks", str(k)]


def session_members(sid):
    """pids of every process whose session id is sid (the killed job: mpirun and its ranks)."""
    pids = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                stat = f.read()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()  # state ppid pgrp session ...
        if int(fields[3]) == sid and fields[0] != "Z":
            pids.append(int(d))
    return pids


def kill_job(p):
    """SIGKILL the job started with start_new_session=True: its process group and every other
    process of its session (mpirun's ranks sit in process groups of their own). Returns the pids
    still alive after 3 s (should be none)."""
    members = session_members(p.pid)
    try:
        os.killpg(p.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    for pid in members:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    p.wait()
    t0 = time.time()
    while time.time() - t0 < 3:
        left = session_members(p.pid)
        if not left:
            return []
        for pid in left:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        time.sleep(0.02)
    return session_members(p.pid)


def checkpoints(run):
    """(step, path) of every final-name checkpoint, oldest first."""
    out = []
    for path in glob.glob(os.path.join(run, "checkpoints", "checkpoint_*.h5")):
        m = STEP_RE.search(path)
        if m:
            out.append((int(m.group(1)), path))
    return sorted(out)


def inspect_all(paths):
    """Run `pyrobed inspect` on every path concurrently (it mostly waits on MPI start-up);
    returns {path: (exit code, output)}."""
    procs = {q: subprocess.Popen([a.pyrobed, "inspect", q], stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, text=True, env=env) for q in paths}
    res = {}
    for q, pr in procs.items():
        out, _ = pr.communicate(timeout=120)
        res[q] = (pr.returncode, out)
    return res


def resume(run, nranks, k, steps, timeout):
    """`pyrobed resume` with the trial's launcher; (exit code, stdout + stderr). A job still
    running after `timeout` s is killed (session-wide) and reported as exit code None."""
    p = subprocess.Popen(launcher(nranks, k, ["resume", run, "--set", f"time.steps={steps}"]),
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                         start_new_session=True)
    try:
        out, _ = p.communicate(timeout=timeout)
        return p.returncode, out
    except subprocess.TimeoutExpired:
        left = kill_job(p)
        out, _ = p.communicate()
        return None, (out or "") + f"\n[resume still running after {timeout} s: killed" + \
            (f"; survivors {left}" if left else "") + "]"


failures = []
pending = []
cleanup = []  # (run directory, run log) of passed trials, removed at the end  # (trial, final checkpoint of the resume, its `pyrobed inspect` process)
totals = dict(trials=0, committed=0, none_committed=0, in_write=0, truncated=0, files=0,
              not_started=0)
t_start = time.time()
for trial in range(a.trials):
    name, nranks, k = MODES[trial % len(MODES)]
    corrupt = trial % 4 == 3
    delay = rng.uniform(0.0, a.max_delay) + (0.3 if nranks else 0.0)
    run = os.path.join(a.workdir, f"t{trial:03d}_{name}")
    log_path = run + ".run.log"
    fails = []
    with open(log_path, "w") as logf:
        p = subprocess.Popen(
            launcher(nranks, k, ["run", a.case, "--out", run, "--set", "time.steps=100000000",
                                 "--set", f"checkpoint.every_steps={a.every_steps}",
                                 "--set", "output.thermo_every=100000000",
                                 "--set", "output.status_every_s=1000"]),
            stdout=logf, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        time.sleep(delay)
        early_exit = p.poll()
        survivors = kill_job(p)
    if early_exit is not None:
        fails.append(f"run ended by itself before the kill (exit {early_exit})")
    if survivors:
        fails.append(f"processes of the job survived SIGKILL: {survivors}")

    # (a) every final-name checkpoint verifies
    ck = checkpoints(run)
    tmps = glob.glob(os.path.join(run, "checkpoints", "*.tmp"))
    in_write = bool(tmps)
    res = inspect_all([q for _, q in ck])
    bad = [q for q, (rc, _) in res.items() if rc != 0]
    for q in bad:
        fails.append(f"(a) inspect {os.path.basename(q)} -> exit {res[q][0]}:\n{res[q][1]}")
    with open(log_path, errors="replace") as f:
        logged = [int(m.group(1)) for m in re.finditer(r"checkpoint_(\d{12})\.h5", f.read())]
    if logged and (not ck or ck[-1][0] < max(logged)):
        fails.append(f"(a) the run logged checkpoint step {max(logged)} but the newest file is "
                     f"{ck[-1][0] if ck else 'none'}")

    # (b)/(c) resume
    what = ""
    if corrupt and ck:
        newest_step, newest = ck[-1]
        size = os.path.getsize(newest)
        os.truncate(newest, size // 2)
        totals["truncated"] += 1
        prev = ck[-2] if len(ck) > 1 else None
        rc, out = resume(run, nranks, k, (prev[0] if prev else newest_step) + RESUME_EXTRA,
                         60 if prev else QUICK)
        skip = [l for l in out.splitlines()
                if "resume: skipped" in l and os.path.basename(newest) in l]
        if not skip or not re.search(r"resume: skipped \S+: \S", skip[0]):
            fails.append(f"(c) no 'resume: skipped {os.path.basename(newest)}: <reason>' line:\n{out}")
        if prev:
            want = f"resume: from {prev[1]} (step {prev[0]})"
            if rc != 0 or want not in out:
                fails.append(f"(c) truncated newest: resume exit {rc}, expected 0 and '{want}':\n{out}")
            what = f"truncated newest -> resume from step {prev[0]}, exit {rc}"
        else:
            if rc != 2 or "no checkpoint that verifies" not in out:
                fails.append(f"(c) truncated only checkpoint: resume exit {rc}, expected 2 and "
                             f"'no checkpoint that verifies':\n{out}")
            what = f"truncated the only checkpoint -> resume exit {rc}"
        final_step = (prev[0] if prev else None)
    elif ck:
        newest_step, newest = ck[-1]
        rc, out = resume(run, nranks, k, newest_step + RESUME_EXTRA, 120)
        want = f"resume: from {newest} (step {newest_step})"
        if rc != 0 or want not in out:
            fails.append(f"(b) resume exit {rc}, expected 0 and '{want}':\n{out}")
        what = f"resume from step {newest_step}, exit {rc}"
        final_step = newest_step
    elif not os.path.exists(os.path.join(run, "case.toml")):
        # killed before the run directory was written: not a run yet, resume refuses it
        rc, out = resume(run, nranks, k, 1000, QUICK)
        if rc not in (1, 2) or not ("Directory does not exist" in out or
                                    "not a run directory" in out):
            fails.append(f"(b) killed before the run directory existed: resume exit {rc}, "
                         f"expected 1 or 2 and 'Directory does not exist'/'not a run directory'"
                         f":\n{out}")
        what = f"killed before the run directory was written -> resume exit {rc}"
        totals["not_started"] += 1
        final_step = None
    else:
        rc, out = resume(run, nranks, k, 1000, QUICK)
        if rc != 2 or "no checkpoint that verifies" not in out:
            fails.append(f"(b) nothing committed: resume exit {rc}, expected 2 and "
                         f"'no checkpoint that verifies':\n{out}")
        what = f"nothing committed -> resume exit {rc}"
        final_step = None
    if final_step is not None and rc == 0:
        final = os.path.join(run, "checkpoints", f"checkpoint_{final_step + RESUME_EXTRA:012d}.h5")
        if not os.path.exists(final):
            fails.append(f"(b) resume wrote no final checkpoint {os.path.basename(final)}")
        else:  # checked at the end, while the next trials run
            pending.append((trial, final, subprocess.Popen(
                [a.pyrobed, "inspect", final], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                text=True, env=env)))

    totals["trials"] += 1
    totals["committed" if ck else "none_committed"] += 1
    totals["in_write"] += in_write
    totals["files"] += len(ck)
    status = "FAIL" if fails else "ok"
    print(f"trial {trial:3d} {name:6s} kill after {delay:5.3f} s: {len(ck)} checkpoint(s)"
          f"{' (newest step ' + str(ck[-1][0]) + ')' if ck else ''}"
          f"{', .tmp present (killed inside a write)' if in_write else ''}; {what}: {status}",
          flush=True)
    for f in fails:
        print(f"  FAILED trial {trial}: {f}", flush=True)
    failures += [(trial, f) for f in fails]
    if not a.keep and not fails:
        cleanup.append((run, log_path))

# Deterministic probe per launcher: a run killed after its directory was written but before any
# checkpoint (checkpoints off) must be refused by resume with exit 2 at once.
for name, nranks, k in MODES:
    run = os.path.join(a.workdir, f"nockpt_{name}")
    with open(run + ".run.log", "w") as logf:
        p = subprocess.Popen(
            launcher(nranks, k, ["run", a.case, "--out", run, "--set", "time.steps=100000000",
                                 "--set", "checkpoint.every_steps=0",
                                 "--set", "checkpoint.every_hours=0",
                                 "--set", "output.thermo_every=100000000"]),
            stdout=logf, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        t0 = time.time()
        while time.time() - t0 < 30 and not os.path.exists(os.path.join(run, "log.txt")):
            time.sleep(0.01)
        time.sleep(0.1)
        survivors = kill_job(p)
    rc, out = resume(run, nranks, k, 1000, QUICK)
    ok = rc == 2 and "no checkpoint that verifies" in out and not survivors
    print(f"probe {name:6s} killed before any checkpoint: resume exit {rc}: "
          f"{'ok' if ok else 'FAIL'}", flush=True)
    if not ok:
        msg = (f"no-checkpoint probe {name}: resume exit {rc}, expected 2 and 'no checkpoint "
               f"that verifies'{'; survivors ' + str(survivors) if survivors else ''}:\n{out}")
        print(f"  FAILED {msg}", flush=True)
        failures.append((f"probe {name}", msg))
    else:
        cleanup.append((run, run + ".run.log"))

for trial, final, pr in pending:
    out, _ = pr.communicate(timeout=120)
    if pr.returncode != 0:
        msg = f"(b) final checkpoint {final} of the resume -> inspect exit {pr.returncode}:\n{out}"
        print(f"  FAILED trial {trial}: {msg}", flush=True)
        failures.append((trial, msg))
        cleanup[:] = [c for c in cleanup if not final.startswith(c[0] + os.sep)]
if not a.keep:
    for run, log_path in cleanup:
        shutil.rmtree(run, ignore_errors=True)
        os.remove(log_path)

secs = time.time() - t_start
print(f"crash_resume: {totals['trials']} trials in {secs:.1f} s: {totals['committed']} with "
      f"checkpoints ({totals['files']} files inspected), {totals['none_committed']} killed before "
      f"the first checkpoint (of which {totals['not_started']} before the run directory was "
      f"written), {totals['in_write']} killed inside a checkpoint write (.tmp "
      f"present), {totals['truncated']} truncated-newest cases; failures: {len(failures)} "
      f"(in {len(set(t for t, _ in failures))} trials/probes)")
sys.exit(1 if failures else 0)
