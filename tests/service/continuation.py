#!/usr/bin/python3
"""Bitwise continuation through the command line (issue: run service).

N steps in one run against k steps + `pyrobed resume` + N - k steps, at the same rank count:
every particle dataset of the final checkpoints and every analysis result must be bitwise equal.
Then the k-step checkpoint resumed on another rank count, and on the same one with its recorded
bin grid altered (as if written by a build with other bins: the resume must balance afresh):
positions and velocities after 100 more steps agree with the uninterrupted run to OTHER_BOUND
relative (max |a - b| / max |a|).

OTHER_BOUND (default 1e-13; other_bound=B sets it) is what another rank count does by round-off:
it reorders the floating-point sums (contact forces, halo sums of the deposited fields, the
pressure solver's dot products), each a change of a few ulp, which 100 steps of these loose and
mixing beds grow to at most 2.8e-16 (measured for the mixing, gas, thermal, thermal gas and
species beds); 1e-13 leaves a factor of 300. The reactive demo bed, settled sand in dense
contact, amplifies the same reordering to 7.9e-12 in v and gets other_bound=1e-10
(tests/service/CMakeLists.txt). A restore error (a field not redistributed, a spring on the wrong
pair, a lost grain) is of order 1e-3 or changes the id set.

With SET... (case overrides, e.g. parallel.rebalance_threshold=1.01 for a run whose cut planes
move, gas grid included) the runs use them, and the whole run must have rebalanced; split=K,M
moves the split from step 250 to K and the other-rank comparison from step 350 to M; steps=N
the run's length from 600 to N.

usage: continuation.py PYROBED MPIEXEC NP K WORKDIR CASE [SET...] [split=K,M] [steps=N]
                       [other_bound=B]
"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

pyrobed, mpiexec, np_ranks, k_ranks, work, case = sys.argv[1:7]
N, K_STEPS, OTHER = 600, 250, 350
OTHER_BOUND = 1e-13
common = ["--set", "output.thermo_every=100", "--set", "output.vtk_every=100",
          "--set", "analysis.sample_every=10", "--set", "analysis.window_steps=200",
          "--set", "checkpoint.every_hours=0"]
overrides = sys.argv[7:]
for override in overrides:
    if override.startswith("split="):
        K_STEPS, OTHER = (int(v) for v in override[len("split="):].split(","))
    elif override.startswith("steps="):
        N = int(override[len("steps="):])
    elif override.startswith("other_bound="):
        OTHER_BOUND = float(override[len("other_bound="):])
    else:
        common += ["--set", override]


def run(args, ranks=np_ranks, analysis=k_ranks):
    cmd = [mpiexec, "--oversubscribe", "-np", str(ranks), pyrobed] + args + \
        ["--analysis-ranks", str(analysis)]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"FAILED ({out.returncode}): {' '.join(cmd)}\n{out.stdout}\n{out.stderr}")
    return out.stdout


def datasets(path, group):
    with h5py.File(path, "r") as f:
        out = {}
        f[group].visititems(lambda n, d: out.__setitem__(n, d[()]) if isinstance(d, h5py.Dataset) else None)
        return out


def by_id(path):
    with h5py.File(path, "r") as f:
        ids = f["particles/id"][()]
        order = np.argsort(ids)
        return ids[order], f["particles/position"][()][order], f["particles/velocity"][()][order]


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
a, b = os.path.join(work, "whole"), os.path.join(work, "split")
whole = run(["run", case, "--out", a, "--set", f"time.steps={N}",
             "--set", f"checkpoint.every_steps={OTHER}"] + common)
first = run(["run", case, "--out", b, "--set", f"time.steps={K_STEPS}"] + common)
c = os.path.join(work, "other")
shutil.copytree(b, c)
g = os.path.join(work, "other_bins")
shutil.copytree(b, g)
second = run(["resume", b, "--set", f"time.steps={N}"])
moves = [out.count("rebalanced at step") for out in (whole, first, second)]
print(f"rebalances: {moves[0]} in the whole run, {moves[1]} + {moves[2]} in the split one")
fails = 0
if overrides and (moves[0] == 0 or moves[0] != moves[1] + moves[2]):
    print("FAILED: the overrides were meant to rebalance (the same times in both runs)")
    fails += 1

ckpt = lambda d, s: os.path.join(d, "checkpoints", f"checkpoint_{s:012d}.h5")
pa, pb = datasets(ckpt(a, N), "particles"), datasets(ckpt(b, N), "particles")
with h5py.File(ckpt(a, N), "r") as f:
    has_gas = "gas" in f
if has_gas:  # gas runs: the gas fields too
    for k, v in datasets(ckpt(a, N), "gas").items():
        pa["gas/" + k] = v
    for k, v in datasets(ckpt(b, N), "gas").items():
        pb["gas/" + k] = v
for name in sorted(pa):
    if not np.array_equal(pa[name], pb[name]):
        print(f"{name}: differs between the whole and the resumed run")
        fails += 1
ra = datasets(os.path.join(a, "analysis", "analysis.h5"), "/")
rb = datasets(os.path.join(b, "analysis", "analysis.h5"), "/")
if sorted(ra) != sorted(rb):
    print(f"analysis datasets differ: {sorted(ra)} vs {sorted(rb)}")
    fails += 1
for name in sorted(set(ra) & set(rb)):
    if not np.array_equal(ra[name], rb[name], equal_nan=ra[name].dtype.kind == "f"):
        print(f"analysis/{name}: differs between the whole and the resumed run")
        fails += 1
print(f"same rank count ({np_ranks}, K = {k_ranks}): {len(pa)} particle and {len(ra)} analysis "
      f"datasets compared bitwise, {fails} differ")

# another rank count: 1 simulation rank (+ the same K) or 2 if the run used 1
other_np = (1 if int(np_ranks) - int(k_ranks) > 1 else 2) + int(k_ranks)
run(["resume", c, "--set", f"time.steps={OTHER}"], ranks=other_np)
ia, xa, va = by_id(ckpt(a, OTHER))
ic, xc, vc = by_id(ckpt(c, OTHER))
ex = np.abs(xa - xc).max() / np.abs(xa).max()
ev = np.abs(va - vc).max() / np.abs(va).max()
print(f"resumed on {other_np} ranks: relative difference after {OTHER - K_STEPS} steps: "
      f"x {ex:.3g}, v {ev:.3g} (limit {OTHER_BOUND:g})")
if not np.array_equal(ia, ic) or not (ex <= OTHER_BOUND and ev <= OTHER_BOUND):
    fails += 1

# the same rank count, but a checkpoint whose cut planes index another bin grid (as one written
# by a build with other bins would): the resume must notice, balance afresh and continue to
# round-off instead of reading the cut bins as planes of this build's grid
with h5py.File(ckpt(g, K_STEPS), "r+") as f:
    bins = f["decomposition/bins"]
    bins[...] = bins[()] + 1
out = run(["resume", g, "--set", f"time.steps={OTHER}"])
ig, xg, vg = by_id(ckpt(g, OTHER))
ex = np.abs(xa - xg).max() / np.abs(xa).max()
ev = np.abs(va - vg).max() / np.abs(va).max()
noticed = "balancing afresh" in out
print(f"checkpoint on another bin grid: noticed {noticed}; relative difference after "
      f"{OTHER - K_STEPS} steps: x {ex:.3g}, v {ev:.3g} (limit {OTHER_BOUND:g})")
if not noticed or not np.array_equal(ia, ig) or not (ex <= OTHER_BOUND and ev <= OTHER_BOUND):
    fails += 1
sys.exit(1 if fails else 0)
