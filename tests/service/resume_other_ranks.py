#!/usr/bin/python3
"""A checkpoint written at P ranks and resumed at P' != P (issue 16: "write at 2, read at 3").

For every pair P:P' of PAIRS (e.g. 2:3,3:2,1:4,4:1): one uninterrupted run of N steps at P ranks
that writes a checkpoint at step K and at step N; a copy of its directory without the step-N
checkpoint is resumed at P' ranks to step N (`pyrobed resume`, which reads the step-K checkpoint
written by P ranks and distributes it over P'). The resumed state at step N is compared with the
uninterrupted run's, dataset by dataset: every floating-point particle dataset (rows matched by
particle id: the same ids must exist in both) and every gas field (cells matched by their global
index), as max |a - b| / max |a| per dataset.

The bounds are what a different rank count does to these scenes by round-off: it reorders
floating-point sums (contact forces summed in another order, halo sums of the deposited fields,
the pressure solver's dot products), each a change of ~1e-16 relative, which the dynamics then
amplify. Measured over all four pairs (200 steps after the resume; docs/verification.md):
- the coupled gas bed (small_bed.toml, 300 grains in a loose bed): at most 8.4e-13 (gas p), so
  bound=1e-11 (the default) for every dataset;
- the reactive demo bed with feeding (demo.toml, 8,928 sand grains settled in dense contact):
  states (positions, velocities, spins, masses, temperatures, gas fields) at most 1.8e-10 (spin),
  so bound=1e-9; the contact-derived datasets (force, torque, heat_contact: a stiffness times an
  overlap that is a small difference of positions, so the relative round-off of the overlap is
  far larger than that of the positions) at most 1.7e-9, so contact_bound=1e-8. Two
  uninterrupted runs on the two rank counts differ by as much (5e-10 in spin, 4e-9 in force and
  torque after 400 steps): the restore adds nothing beyond the rank count's round-off.
A real error of the restore (a field not redistributed, a particle lost or doubled, a spring
given to the wrong pair, gas cells misplaced) is of order 1e-3 or more, or changes the id set.

The test must compare something: it fails unless at least one particle and one gas dataset were
compared per pair and the step-K checkpoint was read on another rank count (the resume log names
the rank count).

With perturb=R the step-K checkpoint's velocity of one grain (the first row, z component) is
multiplied by 1 + R before the resume: ctest resume_other_ranks_detects_change uses R = 1e-6
and expects this test to fail.

usage: resume_other_ranks.py PYROBED MPIEXEC WORKDIR CASE PAIRS [SET...] [split=K,N]
                             [bound=B] [contact_bound=C] [perturb=R]
"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

CONTACT_DERIVED = ("particles/force", "particles/torque", "particles/heat_contact")
pyrobed, mpiexec, work, case, pairs_arg = sys.argv[1:6]
K_STEPS, N = 200, 400
bound, contact_bound, perturb = 1e-11, None, 0.0
in_line_analysis = ["--analysis-ranks", "0"]
common = ["--set", "output.thermo_every=100", "--set", "output.vtk_every=0",
          "--set", "checkpoint.every_hours=0"] + in_line_analysis
for override in sys.argv[6:]:
    if override.startswith("split="):
        K_STEPS, N = (int(v) for v in override[len("split="):].split(","))
    elif override.startswith("bound="):
        bound = float(override[len("bound="):])
    elif override.startswith("perturb="):
        perturb = float(override[len("perturb="):])
    elif override.startswith("contact_bound="):
        contact_bound = float(override[len("contact_bound="):])
    else:
        common += ["--set", override]
contact_bound = bound if contact_bound is None else contact_bound
pairs = [tuple(int(v) for v in p.split(":")) for p in pairs_arg.split(",")]


def run(args, ranks):
    cmd = [mpiexec, "--oversubscribe", "-np", str(ranks), pyrobed] + args
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"FAILED ({out.returncode}): {' '.join(cmd)}\n{out.stdout}\n{out.stderr}")
    return out.stdout


def ckpt(d, s):
    return os.path.join(d, "checkpoints", f"checkpoint_{s:012d}.h5")


def state(path):
    """name -> array: particle datasets ordered by id, gas fields ordered by global index."""
    out = {}
    with h5py.File(path, "r") as f:
        ids = f["particles/id"][()]
        order = np.argsort(ids)
        out["particles/id"] = ids[order]
        for name, d in f["particles"].items():
            # x_at_build: the positions at the last neighbour-list build, a cache that a resume
            # on another rank count rebuilds (its own layout) at the resume step
            if d.dtype.kind == "f" and d.shape[:1] == ids.shape and name != "x_at_build":
                out["particles/" + name] = d[()][order]
        if "gas" in f:
            for name, d in f["gas"].items():
                if name.endswith("_index") or name.startswith("preconditioner"):
                    continue  # the preconditioner is a solver cache, rebuilt on a layout change
                index = f["gas/" + name + "_index"][()]
                out["gas/" + name] = d[()][np.argsort(index)]
    return out


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
fails = 0
wholes = {}
for p_from, p_to in pairs:
    if p_from == p_to:
        sys.exit(f"pair {p_from}:{p_to}: the resume must use another rank count")
    whole = os.path.join(work, f"whole_np{p_from}")
    if p_from not in wholes:
        run(["run", case, "--out", whole, "--set", f"time.steps={N}",
             "--set", f"checkpoint.every_steps={K_STEPS}"] + common, p_from)
        wholes[p_from] = state(ckpt(whole, N))
    resumed = os.path.join(work, f"resume_np{p_from}_to_np{p_to}")
    shutil.copytree(whole, resumed)
    for name in os.listdir(os.path.join(resumed, "checkpoints")):
        if name.startswith("checkpoint_") and name != os.path.basename(ckpt(resumed, K_STEPS)):
            os.remove(os.path.join(resumed, "checkpoints", name))
    if perturb != 0.0:
        with h5py.File(ckpt(resumed, K_STEPS), "r+") as f:
            v = f["particles/velocity"]
            row = v[0]
            row[2] *= 1 + perturb
            v[0] = row
    log = run(["resume", resumed, "--set", f"time.steps={N}"] + in_line_analysis, p_to)
    if f"on {p_to} simulation rank" not in log:
        print(f"{p_from} -> {p_to}: the resume log does not name {p_to} simulation ranks")
        fails += 1
    a, b = wholes[p_from], state(ckpt(resumed, N))
    if not np.array_equal(a["particles/id"], b["particles/id"]):
        print(f"{p_from} -> {p_to}: particle ids differ ({len(a['particles/id'])} uninterrupted, "
              f"{len(b['particles/id'])} resumed)")
        fails += 1
        continue
    if sorted(a) != sorted(b):
        print(f"{p_from} -> {p_to}: datasets differ: {sorted(set(a) ^ set(b))}")
        fails += 1
    compared = {"particles": 0, "gas": 0}
    worst = (0.0, 0.0, "")
    for name in sorted(set(a) & set(b)):
        if name == "particles/id":
            continue
        scale = np.abs(a[name]).max() if a[name].size else 0.0
        diff = np.abs(a[name] - b[name]).max() if a[name].size else 0.0
        rel = diff / scale if scale > 0 else (0.0 if diff == 0 else np.inf)
        compared[name.split("/")[0]] += 1
        limit = contact_bound if name in CONTACT_DERIVED else bound
        worst = max(worst, (rel / limit, rel, name))
        if not rel <= limit:
            print(f"{p_from} -> {p_to}: {name}: relative difference {rel:.3g} above {limit:g}")
            fails += 1
    worst_limit = contact_bound if worst[2] in CONTACT_DERIVED else bound
    print(f"checkpoint of step {K_STEPS} written at {p_from} rank(s), resumed at {p_to} to step "
          f"{N}: {len(a['particles/id'])} particles, {compared['particles']} particle and "
          f"{compared['gas']} gas datasets compared; closest to its bound: {worst[2]}, relative "
          f"difference {worst[1]:.3g} (bound {worst_limit:g})")
    if compared["particles"] == 0 or compared["gas"] == 0 or len(a["particles/id"]) == 0:
        print(f"{p_from} -> {p_to}: nothing compared")
        fails += 1
sys.exit(1 if fails else 0)
