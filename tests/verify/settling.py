#!/usr/bin/python3
"""Single-particle settling (issue 4): terminal velocity of a 50 µm sand grain in N2 at 773 K
within 2 % of Schiller-Naumann (0.0986385 m/s, computed by coupling::terminal_velocity; PHYSICS.md
§5 gives 0.0986). usage: settling.py PYROBED CASE WORKDIR [MPIEXEC NP]"""
import glob
import subprocess
import sys

import h5py

pyrobed, case, work = sys.argv[1:4]
cmd = [pyrobed, "run", case, "--out", work]
if len(sys.argv) > 5:
    cmd = [sys.argv[4], "--oversubscribe", "-np", sys.argv[5]] + cmd
r = subprocess.run(cmd, capture_output=True, text=True)
if r.returncode != 0:
    sys.exit(f"run failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
with h5py.File(sorted(glob.glob(work + "/checkpoints/checkpoint_*.h5"))[-1], "r") as f:
    v = -f["particles/velocity"][()][0, 2]
ref = 0.0986385
err = (v - ref) / ref
print(f"terminal velocity {v:.6g} m/s, Schiller-Naumann {ref} m/s, relative error {err:+.3%}")
sys.exit(0 if abs(err) < 0.02 else 1)
