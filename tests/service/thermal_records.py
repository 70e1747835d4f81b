#!/usr/bin/python3
"""Thermal records end to end through the command line (tests/service/thermal_bed.toml).

The bed runs with `pyrobed run` at 2 simulation ranks, once with the analysis in-line
(--analysis-ranks 0, mpiexec -np 2) and once on its own rank (--analysis-ranks 1, -np 3):
- analysis.h5's temperature_profile and heat_rates groups are bitwise equal between the two
  (exact accumulators; the two runs' particle states are the same bits: same simulation ranks);
- the last window holds only the final step (closed as partial at finish), so its statistics
  equal direct ones of the final checkpoint's particles: counts and min/max exactly, means and
  heat sums to 1e-13 relative (fixed point 2^-64 per value against a float sum);
- heat by contact only moves heat between grains (adiabatic walls, no gas): the contact sums of
  the two materials cancel to 1e-10 of one of them; the shares sum to 1 (2 ulp);
- the VTK pieces of the final step (live, and from `pyrobed export-vtk` of the checkpoint) carry
  a `temperature` array bitwise equal to the checkpoint's, and the heat-rate arrays;
- `pyrobed monitor --once` shows the T_p line with both materials.

usage: thermal_records.py PYROBED MPIEXEC WORKDIR CASE
"""
import math
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

pyrobed, mpiexec, work, case = sys.argv[1:5]
STEPS = 600
fails = 0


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


def group(path, name):
    with h5py.File(path, "r") as f:
        if name not in f:
            sys.exit(f"FAILED: {path} has no group {name}")
        return {k: f[name][k][()] for k in f[name] if isinstance(f[name][k], h5py.Dataset)}


def read_pvtp(path):
    r = vtk.vtkXMLPPolyDataReader()
    r.SetFileName(path)
    r.Update()
    pd = r.GetOutput().GetPointData()
    arrays = {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i)) for i in range(pd.GetNumberOfArrays())}
    return arrays


shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
runs = {}
for k, np_ranks in ((0, 2), (1, 3)):
    d = os.path.join(work, f"k{k}")
    run(["run", case, "--out", d, "--set", f"time.steps={STEPS}"], np_ranks, k)
    runs[k] = d

# 1. bitwise equal task results for K = 0 and K = 1
for task in ("temperature_profile", "heat_rates"):
    a = group(os.path.join(runs[0], "analysis", "analysis.h5"), task)
    b = group(os.path.join(runs[1], "analysis", "analysis.h5"), task)
    if sorted(a) != sorted(b):
        fail(f"{task}: datasets differ: {sorted(a)} vs {sorted(b)}")
    for name in a:
        if a[name].dtype != b[name].dtype or a[name].tobytes() != b[name].tobytes():
            fail(f"{task}/{name} differs between K = 0 and K = 1")
    print(f"{task}: {len(a)} datasets bitwise equal for K = 0 and K = 1")
    if not os.path.exists(os.path.join(runs[1], "analysis", task + ".csv")):
        fail(f"no {task}.csv")

tp = group(os.path.join(runs[0], "analysis", "analysis.h5"), "temperature_profile")
hr = group(os.path.join(runs[0], "analysis", "analysis.h5"), "heat_rates")

# 2. the last (partial) window against the final checkpoint
ckpt = os.path.join(runs[0], "checkpoints", f"checkpoint_{STEPS:012d}.h5")
with h5py.File(ckpt, "r") as f:
    ids = f["particles/id"][()]
    mat = f["particles/material"][()]
    T = f["particles/temperature"][()]
    q = {m: f[f"particles/heat_{m}"][()] for m in ("convection", "contact", "pfp")}
    exported_attr = f["particles/temperature"].attrs.get("exported")
if exported_attr != 1:
    fail(f"particles/temperature has exported = {exported_attr}, expected 1")
if tp["n_samples"][-1] != 1 or tp["step_begin"][-1] != STEPS or tp["complete"][-1] != 0:
    fail(f"last window: n_samples {tp['n_samples'][-1]}, step_begin {tp['step_begin'][-1]}")
checked = 0
for m in (0, 1):
    sel = mat == m
    n = int(sel.sum())
    if n == 0:
        fail(f"material {m}: no particles")
        continue
    if tp["count_all_heights"][-1, m] != n or hr["count"][-1, m] != n:
        fail(f"material {m}: counts {tp['count_all_heights'][-1, m]}, {hr['count'][-1, m]} != {n}")
    if tp["min_temperature_all_heights"][-1, m] != T[sel].min() or \
            tp["max_temperature_all_heights"][-1, m] != T[sel].max():
        fail(f"material {m}: min/max differ from the checkpoint")
    mean = math.fsum(T[sel]) / n
    if abs(tp["mean_temperature_all_heights"][-1, m] - mean) > 1e-13 * mean:
        fail(f"material {m}: mean {tp['mean_temperature_all_heights'][-1, m]} vs {mean}")
    for mech in ("convection", "contact", "pfp"):
        s = math.fsum(q[mech][sel])
        got = hr[f"sum_{mech}"][-1, m]
        if abs(got - s) > 1e-13 * max(abs(s), 1e-300) + 1e-15:
            fail(f"material {m}: sum_{mech} {got} vs {s}")
    checked += 1
    print(f"material {m}: {n} grains, T_p mean {mean:.6g} K in [{T[sel].min():.6g}, "
          f"{T[sel].max():.6g}], contact heat {math.fsum(q['contact'][sel]):.6g} W")
if checked != 2:
    fail("not every material was checked")
# the two materials were hot and cold and exchange heat by contact only
if not (tp["mean_temperature_all_heights"][-1, 0] > tp["mean_temperature_all_heights"][-1, 1]):
    fail("the hot material is not the warmer one")
if not (hr["sum_contact"][:, 0] < 0).all() or not (hr["sum_contact"][:, 1] > 0).all():
    fail("heat did not flow from the hot to the cold material in every window")
balance = hr["sum_contact"][:, 0] + hr["sum_contact"][:, 1] + hr["sum_contact"][:, 2]
if np.abs(balance).max() > 1e-10 * np.abs(hr["sum_contact"][:, 0]).max():
    fail(f"contact heat does not cancel: {balance}")
shares = hr["share_convection"][:, :2] + hr["share_conduction"][:, :2]
if not np.isfinite(shares).all() or np.abs(shares - 1).max() > 2 * np.finfo(float).eps:
    fail(f"heat shares do not sum to 1: {shares}")
if (hr["share_conduction"][:, :2] != 1).any():
    fail("without a gas all heat should go by conduction")
print(f"heat shares: conduction {hr['share_conduction'][-1, :2]}, sums - 1 "
      f"{np.abs(shares - 1).max():.3g}; contact balance {np.abs(balance).max():.3g} W")

# 3. VTK temperature = checkpoint temperature (live pieces of both runs, and export-vtk)
exported = os.path.join(work, "exported")
subprocess.run([pyrobed, "export-vtk", ckpt, "--out", exported], check=True,
               capture_output=True)
order = np.argsort(ids)
for pvtp in (os.path.join(runs[0], "vtk", f"particles_{STEPS:012d}.pvtp"),
             os.path.join(runs[1], "vtk", f"particles_{STEPS:012d}.pvtp"),
             os.path.join(exported, f"particles_{STEPS:012d}.pvtp")):
    arrays = read_pvtp(pvtp)
    missing = [a for a in ("temperature", "heat_convection", "heat_contact", "heat_pfp", "mass")
               if a not in arrays]
    if missing:
        fail(f"{pvtp}: no arrays {missing} (has {sorted(arrays)})")
        continue
    vorder = np.argsort(arrays["id"])
    if not np.array_equal(arrays["id"][vorder], ids[order]):
        fail(f"{pvtp}: other particle ids")
        continue
    if arrays["temperature"][vorder].tobytes() != T[order].tobytes():
        fail(f"{pvtp}: temperature differs from the checkpoint")
    if arrays["heat_contact"][vorder].tobytes() != q["contact"][order].tobytes():
        fail(f"{pvtp}: heat_contact differs from the checkpoint")
    print(f"{os.path.relpath(pvtp, work)}: temperature and heat_contact of {len(ids)} grains "
          "bitwise the checkpoint's")

# 4. the monitor shows T_p per material
for k, d in runs.items():
    out = subprocess.run([pyrobed, "monitor", d, "--once"], capture_output=True, text=True).stdout
    line = [l for l in out.splitlines() if l.startswith("T_p ")]
    if not line or "hot " not in line[0] or "cold " not in line[0]:
        fail(f"monitor of K = {k}: no T_p line with both materials:\n{out}")
    else:
        print(f"monitor (K = {k}): {line[0]}")

sys.exit(1 if fails else 0)
