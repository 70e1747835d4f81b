#!/usr/bin/python3
"""Exit events end to end through the command line (cases/verify/small_bed_feed.toml).

The fed bed runs with `pyrobed run` at 2 simulation ranks, once with the analysis in-line
(--analysis-ranks 0, -np 2) and once on its own rank (--analysis-ranks 1, -np 3), and a third
time as 1500 steps + `pyrobed resume` to 3000 (in-line):
- the exits group of analysis.h5: its total count equals the final checkpoint's exit count
  (simulation/exited), and with the fed and present particles it balances exactly:
  initial + fed - exited = present;
- the exits group is bitwise equal between K = 0 and K = 1 (exact accumulators, the same
  particle states) and between the uninterrupted and the resumed run;
- every particle in the final checkpoint has a unique id below simulation/next_id;
- the resumed run's final particles (ids, positions, birth times) equal the uninterrupted run's
  bitwise.

usage: exits_run.py PYROBED MPIEXEC WORKDIR CASE
"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

pyrobed, mpiexec, work, case = sys.argv[1:5]
fails = 0
INITIAL = 300  # the lattice of small_bed


def fail(msg):
    global fails
    fails += 1
    print("FAILED: " + msg)


def run(args, ranks, analysis):
    cmd = [mpiexec, "--oversubscribe", "-np", str(ranks), pyrobed] + args + \
        ["--analysis-ranks", str(analysis)]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"FAILED ({out.returncode}): {' '.join(cmd)}\n{out.stdout}\n{out.stderr}")
    return out.stdout


def exits(run_dir):
    with h5py.File(os.path.join(run_dir, "analysis", "analysis.h5"), "r") as f:
        if "exits" not in f:
            sys.exit(f"FAILED: {run_dir}/analysis/analysis.h5 has no group exits")
        return {k: f["exits"][k][()] for k in f["exits"]}


def final_checkpoint(run_dir):
    d = os.path.join(run_dir, "checkpoints")
    return os.path.join(d, sorted(p for p in os.listdir(d) if p.endswith(".h5"))[-1])


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
dirs = {k: os.path.join(work, k) for k in ("k0", "k1", "resumed")}
common = ["--set", "analysis.window_steps=500", "--set", "analysis.sample_every=100"]
run(["run", case, "--out", dirs["k0"]] + common, 2, 0)
run(["run", case, "--out", dirs["k1"]] + common, 3, 1)
run(["run", case, "--out", dirs["resumed"], "--set", "time.steps=1500"] + common, 2, 0)
run(["resume", dirs["resumed"], "--set", "time.steps=3000"], 2, 0)

with h5py.File(final_checkpoint(dirs["k0"]), "r") as f:
    sim = dict(f["simulation"].attrs)
    fed = int(f["feeders/state"][0])
    ids = f["particles/id"][()]
exited, next_id = int(sim["exited"]), int(sim["next_id"])
e = exits(dirs["k0"])
total = int(e["count"].sum())
print(f"fed {fed}, exited {exited} (exits task {total}: per material {e['count'].sum(axis=0)}), "
      f"present {len(ids)}, next id {next_id}")
if total != exited:
    fail(f"exits task counts {total}, the checkpoint {exited}")
if INITIAL + fed - exited != len(ids):
    fail(f"count balance: {INITIAL} + {fed} - {exited} != {len(ids)}")
if len(np.unique(ids)) != len(ids) or ids.max() >= next_id:
    fail("ids not unique or not below next_id")
if exited == 0 or fed == 0 or e["count"].sum(axis=0)[1] == 0:
    fail("the scene fed or removed no cellulose: the test checks nothing")
for other in ("k1", "resumed"):
    o = exits(dirs[other])
    for k in ("count", "mass", "mean_residence_time"):
        if not np.array_equal(e[k], o[k], equal_nan=(k != "count")):
            fail(f"exits/{k} differs between k0 and {other}: {e[k]} vs {o[k]}")
# the resumed run continues bitwise (same rank count): ids, positions and birth times
def state(run_dir):
    with h5py.File(final_checkpoint(run_dir), "r") as f:
        ids = f["particles/id"][()]
        order = np.argsort(ids)
        return {k: f["particles/" + k][()][order] for k in ("id", "position", "birth_time")}


a, b = state(dirs["k0"]), state(dirs["resumed"])
for k in a:
    if a[k].shape != b[k].shape or not np.array_equal(a[k], b[k]):
        fail(f"particles/{k} of the resumed run differs from the uninterrupted one")
print("OK" if fails == 0 else f"{fails} failure(s)")
sys.exit(1 if fails else 0)
