#!/usr/bin/python3
"""The paper's bed with heat transfer, reduced (cases/hu2019/thermal_ci.toml, issue 12):

1. the inlet at the bed's 773 K: every grain and every gas cell stays at 773 K to 0.1 K (the
   issue's bound; the exchange of equal temperatures is exactly zero, so any drift would come
   from a spurious source: compression work, a wrong deposit, an unbalanced conduction term);
2. the inlet at 300 K: the bed cools, the temperatures stay within [300, 773] K (the cell-wise
   exchange keeps the gas within the temperatures present), and the run reports the bed's
   cooling rate and the heat its grains receive by mechanism (heat_rates task).

usage: thermal_bed.py PYROBED CASE WORKDIR [MPIEXEC NP]
"""
import glob
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from verify_run import run_case  # noqa: E402

pyrobed, case, work = sys.argv[1:4]
extra = ["--set", "checkpoint.every_steps=500", "--set", "checkpoint.keep=10", "--set", "analysis.sample_every=100",
         "--set", "analysis.window_steps=1000"]
ok = True


def checkpoints(d):
    out = []
    for name in sorted(glob.glob(d + "/checkpoints/checkpoint_*.h5")):
        with h5py.File(name) as f:
            out.append((float(f.attrs["time"]), f["particles/temperature"][()],
                        f["gas/temperature"][()]))
    return out


# 1. inlet at 773 K
hot = os.path.join(work, "inlet_773")
run_case(pyrobed, case, hot, *sys.argv[4:6], extra=extra + ["--set", "gas.z_lo_temperature_k=773.0"])
worst = 0.0
for t, tp, tg in checkpoints(hot):
    worst = max(worst, np.abs(tp - 773).max(), np.abs(tg - 773).max())
print(f"inlet at 773 K: largest |T - 773 K| of grains and gas {worst:.3g} K (bound 0.1 K)")
ok &= worst <= 0.1

# 2. inlet at 300 K
cold = os.path.join(work, "inlet_300")
run_case(pyrobed, case, cold, *sys.argv[4:6], extra=extra)
series = checkpoints(cold)
assert len(series) >= 4, len(series)
lo = min(min(tp.min(), tg.min()) for _, tp, tg in series)
hi = max(max(tp.max(), tg.max()) for _, tp, tg in series)
mean = [tp.mean() for _, tp, _ in series]
times = [t for t, _, _ in series]
rate = (mean[-1] - mean[len(mean) // 2]) / (times[-1] - times[len(mean) // 2])
print(f"inlet at 300 K: temperatures within [{lo:.2f}, {hi:.4f}] K; bed mean {mean[0]:.4f} -> "
      f"{mean[-1]:.4f} K over {times[-1]:.4g} s, cooling rate over the second half {rate:.4g} K/s")
ok &= lo >= 300 - 1e-9 and hi <= 773 + 1e-9
ok &= all(b < a for a, b in zip(mean, mean[1:]))
with h5py.File(os.path.join(cold, "analysis", "analysis.h5")) as f:
    g = f["heat_rates"]
    names = {k: g[k][()] for k in g}
last = -1
for k in ("sum_convection", "sum_contact", "sum_pfp", "share_convection", "share_conduction"):
    print(f"  heat_rates {k} (last window, sand): {names[k][last][0]:.4g}")
sys.exit(0 if ok else 1)
