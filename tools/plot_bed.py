#!/usr/bin/python3
"""Plots the gas analyses of a CFD-DEM run (RUN/analysis/analysis.h5): the bed pressure drop and
the bed height against time, the space-time map of the layer-mean solid fraction (bubbles rise
as light streaks), and the time-averaged gas volume fraction of the last window (y-averaged).

usage: /usr/bin/python3 tools/plot_bed.py RUN [--out FILE.png] [--weight-per-area PA]
(--weight-per-area draws the bed weight / cross-section, the plateau of a fluidized bed)
"""
import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
ap.add_argument("run")
ap.add_argument("--out")
ap.add_argument("--weight-per-area", type=float)
args = ap.parse_args()
path = os.path.join(args.run, "analysis", "analysis.h5")
out = args.out or os.path.join(args.run, "analysis", "bed.png")
with h5py.File(path, "r") as f:
    missing = [g for g in ("bed_pressure_drop", "bed_height", "gas_fraction_field") if g not in f]
    if missing:
        sys.exit(f"{path}: no {', '.join(missing)} (a run without a gas phase?)")
    dp, hb, gf = f["bed_pressure_drop"], f["bed_height"], f["gas_fraction_field"]
    t, drop = dp["time"][()], dp["pressure_drop"][()]
    th, surface, centroid = hb["time"][()], hb["surface_height"][()], hb["centroid_height"][()]
    phi, z = hb["solid_fraction"][()], hb["z_center"][()]
    eps, x, zc = gf["eps_f_mean"][()], gf["x_center"][()], gf["z_center"][()]
    n_samples, complete = gf["n_samples"][()], gf["complete"][()]
if len(t) == 0 or eps.shape[0] == 0:
    sys.exit(f"{path}: no samples yet")

fig, ax = plt.subplots(2, 2, figsize=(11, 8))
ax[0, 0].plot(t, drop, lw=0.8)
if args.weight_per_area:
    ax[0, 0].axhline(args.weight_per_area, color="k", ls="--", lw=0.8, label="weight / area")
    ax[0, 0].legend()
ax[0, 0].set(xlabel="time [s]", ylabel="bed pressure drop [Pa]")
ax[0, 1].plot(th, 1e3 * surface, lw=0.8, label="surface")
ax[0, 1].plot(th, 1e3 * centroid, lw=0.8, label="2 x centroid")
ax[0, 1].set(xlabel="time [s]", ylabel="bed height [mm]")
ax[0, 1].legend()
top = max(1e3 * surface.max() * 1.5, 1e3 * z[min(len(z) - 1, 3)])
im = ax[1, 0].pcolormesh(th, 1e3 * z, phi.T, shading="nearest", cmap="viridis", vmin=0,
                         vmax=max(0.65, phi.max()))
ax[1, 0].set(xlabel="time [s]", ylabel="z [mm]", ylim=(0, top),
             title="layer-mean solid fraction")
fig.colorbar(im, ax=ax[1, 0])
full = [w for w in range(len(complete)) if complete[w]]
last = full[-1] if full else eps.shape[0] - 1  # the last complete window, if any
im = ax[1, 1].pcolormesh(1e3 * x, 1e3 * zc, eps[last].mean(axis=1), shading="nearest",
                         cmap="RdBu_r", vmin=0.35, vmax=1.0)
ax[1, 1].set(xlabel="x [mm]", ylabel="z [mm]", ylim=(0, top), aspect="equal",
             title=f"time-averaged eps_f, window {last} ({n_samples[last]} samples)")
fig.colorbar(im, ax=ax[1, 1])
fig.tight_layout()
fig.savefig(out, dpi=110)
print(out)
