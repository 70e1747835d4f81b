#!/usr/bin/python3
"""The live status of a fed bed with removal (cases/verify/small_bed_feed.toml) through the
command line: `pyrobed run` at 2 simulation ranks with an analysis rank, then RUN/live/status.json
and `pyrobed monitor RUN --once` (docs/monitoring.md):
- exited_particles equals the final checkpoint's exit count (simulation/exited);
- particles.by_material adds up to particles.total, which equals the final checkpoint's count;
- residence (the RTD mean per material of the residence_time_distribution summary, %.6g text)
  equals the mean residence time of the exits task's first W windows recombined from their
  per-window counts and means, for some W >= 1 closed windows (the final status is sent before
  the last windows close): 1e-5 relative (%.6g rounds to 5e-6; the recombination a few
  roundings);
- the dashboard shows the "residence" and "particles" lines with these numbers.

usage: check_status_residence.py PYROBED MPIEXEC WORKDIR CASE
"""
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

pyrobed, mpiexec, work, case = sys.argv[1:5]
shutil.rmtree(work, ignore_errors=True)
cmd = [mpiexec, "--oversubscribe", "-np", "3", pyrobed, "run", case, "--out", work,
       "--analysis-ranks", "1", "--set", "analysis.window_steps=500",
       "--set", "analysis.sample_every=100"]
out = subprocess.run(cmd, capture_output=True, text=True)
if out.returncode != 0:
    sys.exit(f"FAILED ({out.returncode}): {' '.join(cmd)}\n{out.stdout}\n{out.stderr}")

with open(os.path.join(work, "live", "status.json")) as f:
    status = json.load(f)
ckpt_dir = os.path.join(work, "checkpoints")
final = os.path.join(ckpt_dir, sorted(p for p in os.listdir(ckpt_dir) if p.endswith(".h5"))[-1])
with h5py.File(final, "r") as f:
    exited = int(f["simulation"].attrs["exited"])
    present = len(f["particles/id"][()])
with open(os.path.join(work, "case.toml"), "rb") as f:
    import tomllib
    names = [m["name"] for m in tomllib.load(f)["materials"]]
with h5py.File(os.path.join(work, "analysis", "analysis.h5"), "r") as f:
    count = f["exits/count"][()].astype(float)  # [window, material slot]
    mean = np.nan_to_num(f["exits/mean_residence_time"][()])

fails = []
if status["state"] != "finished":
    fails.append(f"state {status['state']!r}")
if status.get("exited_particles") != exited or exited == 0:
    fails.append(f"exited_particles {status.get('exited_particles')}, checkpoint {exited}")
by = status["particles"]["by_material"]
if sum(by.values()) != status["particles"]["total"] or status["particles"]["total"] != present:
    fails.append(f"particles {status['particles']}, checkpoint {present}")
res = {r["material"]: r["mean_s"] for r in status["residence"]}
if not res:
    fails.append("no RTD mean in status.json")
closed = None
for w in range(1, count.shape[0] + 1):
    n = count[:w].sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        m = (count[:w] * mean[:w]).sum(axis=0) / n
    want = {names[k]: m[k] for k in range(len(names)) if n[k] > 0}
    if want.keys() == res.keys() and all(abs(res[k] - want[k]) <= 1e-5 * want[k] for k in want):
        closed = w
if closed is None:
    fails.append(f"RTD means {res} match no prefix of the exits task's windows")

dash = subprocess.run([pyrobed, "monitor", work, "--once"], capture_output=True, text=True,
                      env=dict(os.environ, COLUMNS="200")).stdout
line = next((l for l in dash.splitlines() if l.startswith("residence    ")), "")
if f"; {exited} exited" not in line or not all(f"{k} " in line for k in res):
    fails.append(f"dashboard residence line: {line!r}")
parts = next((l for l in dash.splitlines() if l.startswith("particles    ")), "")
if not all(f"{k} {v}" in parts for k, v in by.items()):
    fails.append(f"dashboard particles line: {parts!r}")
if fails:
    sys.exit("FAILED: " + "; ".join(fails) + "\n" + dash)
print(f"status residence {res} = exits task over {closed} closed window(s); exited {exited}; "
      f"particles {by}")
print(line)
