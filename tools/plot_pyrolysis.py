#!/usr/bin/python3
"""Product yields against time and the tar field of a reactive run (pyrolysis, docs/chemistry.md).

usage: tools/plot_pyrolysis.py RUN [--time T] [--out PNG]

Left: the char, tar and gas yields and the biomass not yet converted against time, per kg of
biomass (initial + fed), from RUN/budget.csv (docs/chemistry.md, "Budget"): char = char in the
particles + char that left with them; tar and gas = what the gas holds + what left through the
outlet (tar cracked to gas counts as gas). Right: the depth-averaged tar mass fraction Y_tar at the fluid snapshot nearest
to --time (default: the last), x across, z up, with the biomass particles of the particle
snapshot at the same step drawn over it, coloured by their conversion 1 - (cellulose + active) /
initial wood mass. Reads the VTK files itself (tools/plot_snapshots.py): numpy and matplotlib
only.
"""
import argparse
import csv
import os
import re
import sys
import xml.etree.ElementTree as ET

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_snapshots import domain_mm, read_appended, read_field  # noqa: E402


def snapshots(run, name):
    """(time, path) of the snapshots in RUN/vtk/NAME.pvd."""
    pvd = os.path.join(run, "vtk", name + ".pvd")
    if not os.path.exists(pvd):
        raise SystemExit(f"{pvd}: no such file (a run with output.vtk_every > 0 writes it)")
    root = ET.parse(pvd).getroot()
    return [(float(d.get("timestep")), os.path.join(os.path.dirname(pvd), d.get("file")))
            for d in root.iter("DataSet")]


def particle_array(pvtp, name, dtype="Float64"):
    """One point array of every piece of a .pvtp, concatenated."""
    root = ET.parse(pvtp).getroot()
    out = []
    for piece in root.iter("Piece"):
        _, vals, ncomp = read_appended(os.path.join(os.path.dirname(pvtp), piece.get("Source")),
                                       name, dtype)
        out.append(vals.reshape(-1, ncomp) if ncomp > 1 else vals)
    return np.concatenate(out) if out else np.zeros(0)


def read_budget(run):
    """Columns of RUN/budget.csv as float arrays (None if the run has none)."""
    path = os.path.join(run, "budget.csv")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    head, body = rows[0], rows[1:]
    return {h: np.array([float(r[k]) for r in body]) for k, h in enumerate(head)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("--time", type=float, help="snapshot time, s (default: the last)")
    ap.add_argument("--out", help="PNG (default RUN/analysis/pyrolysis.png)")
    args = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_y, ax_t) = plt.subplots(1, 2, figsize=(11, 5.5),
                                     gridspec_kw={"width_ratios": [1.3, 1]})
    b = read_budget(args.run)
    if b is None:
        ax_y.text(0.5, 0.5, "no budget.csv in this run", ha="center", transform=ax_y.transAxes)
    else:
        # before anything is fed (and without initial biomass) the yields have no basis
        has_basis = (b["yield_char_1"] + b["yield_tar_1"] + b["yield_gas_1"]
                     + b["unconverted_1"]) > 0
        t = b["time_s"][has_basis]
        for key, label, colour in (("yield_char_1", "char", "k"),
                                   ("yield_tar_1", "tar", "tab:orange"),
                                   ("yield_gas_1", "gas", "tab:blue"),
                                   ("unconverted_1", "not yet converted", "tab:green")):
            ax_y.plot(t, b[key][has_basis], color=colour, label=label)
        ax_y.set_xlabel("time (s)")
        ax_y.set_ylabel("kg per kg of biomass (initial + fed)")
        ax_y.set_ylim(0, 1)
        ax_y.grid(alpha=0.3)
        ax_y.legend(loc="upper left")
        ax_y.set_title("product yields")

    fluid = snapshots(args.run, "fluid")
    want = fluid[-1][0] if args.time is None else args.time
    time, pvtr = min(fluid, key=lambda s: abs(s[0] - want))
    y_tar = read_field(pvtr, "Y_tar").mean(axis=1)
    width, height = domain_mm(args.run)
    im = ax_t.imshow(y_tar, origin="lower", extent=(0, width, 0, height), aspect="equal",
                     cmap="Oranges", vmin=0)
    fig.colorbar(im, ax=ax_t, label="Y_tar (depth average)")
    step = re.search(r"fluid_(\d+)", pvtr).group(1)
    pvtp = os.path.join(args.run, "vtk", f"particles_{step}.pvtp")
    if os.path.exists(pvtp):
        wood0 = particle_array(pvtp, "initial_wood_mass")
        bio = wood0 > 0
        if bio.any():
            x = particle_array(pvtp, "Points")[bio] * 1e3
            wood = (particle_array(pvtp, "cellulose_mass") + particle_array(pvtp, "active_mass"))
            conv = 1 - wood[bio] / wood0[bio]
            sc = ax_t.scatter(x[:, 0], x[:, 2], c=conv, cmap="viridis", vmin=0, vmax=1, s=8,
                              edgecolors="none")
            fig.colorbar(sc, ax=ax_t, label="biomass conversion")
    ax_t.set_xlabel("x (mm)")
    ax_t.set_ylabel("z (mm)")
    ax_t.set_title(f"tar at t = {time:.3g} s")
    fig.tight_layout()
    out = args.out or os.path.join(args.run, "analysis", "pyrolysis.png")
    fig.savefig(out, dpi=110)
    print(f"figure -> {out}")


if __name__ == "__main__":
    main()
