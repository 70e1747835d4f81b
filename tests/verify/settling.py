#!/usr/bin/python3
"""Single-particle settling (issue 4): terminal velocity of a 50 µm sand grain in N2 at 773 K
within 2 % of Schiller-Naumann (0.0986385 m/s, computed by coupling::terminal_velocity; PHYSICS.md
§5 gives 0.0986). usage: settling.py PYROBED CASE WORKDIR [MPIEXEC NP]"""
import glob
import sys

import h5py

from verify_run import run_case  # noqa: E402  (tests/verify/verify_run.py)

pyrobed, case, work = sys.argv[1:4]
run_case(pyrobed, case, work, *sys.argv[4:6])
with h5py.File(sorted(glob.glob(work + "/checkpoints/checkpoint_*.h5"))[-1], "r") as f:
    v = -f["particles/velocity"][()][0, 2]
ref = 0.0986385
err = (v - ref) / ref
print(f"terminal velocity {v:.6g} m/s, Schiller-Naumann {ref} m/s, relative error {err:+.3%}")
sys.exit(0 if abs(err) < 0.02 else 1)
