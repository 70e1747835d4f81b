#!/usr/bin/python3
"""The numbers of a reactive run that the paper's Table 4 reports, and the conversion history.

usage: tools/pyrolysis_summary.py RUN [RUN ...] [--paper-pattern N ...] [--since T] [--png F]
                                  [--json F]

Per run:
- Yields (RUN/budget.csv, docs/chemistry.md "Budget"): at the last line, per kg of biomass fed
  (+ initial), and per kg converted, i.e. divided by 1 - unconverted: the biomass still
  converting in the bed counts in neither char, tar nor gas, so the converted basis is the one
  to compare with the paper's steady yields. With --since T also the yields of what was
  converted after T: the differences of the cumulative products over [T, end] divided by the
  difference of the converted mass.
- Residence time at exit (RUN/analysis/exits.csv, the `exits` task): count and mean of the
  biomass particles that left, over all windows (the windows' means weighted by their counts).
- Conversion against age (RUN/vtk particle snapshots): every biomass particle of every snapshot
  gives (age = t - birth_time, conversion X = 1 - (cellulose + active) / initial wood mass,
  d/d0, T_p); their means per age bin; the time to complete pyrolysis is the first age bin
  whose mean X reaches 0.99 (and the ages where it reaches 0.5 and 0.9).
The paper's values (Hu et al. 2019, Table 4; PHYSICS.md §4) for --paper-pattern are printed
beside. --png draws the conversion, d/d0 and T_p against age and the yields against time of
every run. numpy and matplotlib only (/usr/bin/python3).
"""
import argparse
import csv
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_pyrolysis import particle_array, read_budget, snapshots  # noqa: E402

# Hu et al. 2019 (PHYSICS.md §4): char, tar, gas yields (Table 4), the mean residence time (s,
# Fig. 6) and the mean dense-bed residence (s, Table 5) per shrinkage pattern
PAPER = {1: (0.0227, 0.8147, 0.1627, 2.28, 1.472), 2: (0.0233, 0.8125, 0.1643, 2.32, 1.243),
         3: (0.0231, 0.8112, 0.1657, 2.32, 1.269), 4: (0.0233, 0.8129, 0.1638, 3.20, 1.174)}


def exits(run, material):
    """(count, mean residence time s) of the particles of `material` that left the domain."""
    path = os.path.join(run, "analysis", "exits.csv")
    if not os.path.exists(path):
        return 0, math.nan
    n, s = 0, 0.0
    with open(path) as f:
        for r in csv.DictReader(line for line in f if not line.startswith("#")):
            if r["material"] != str(material) or int(r["count"]) == 0:
                continue
            n += int(r["count"])
            s += int(r["count"]) * float(r["mean_residence_time_s"])
    return n, (s / n if n else math.nan)


def conversion_history(run, material, bin_s):
    """Mean conversion, d/d0 and T_p per age bin over every snapshot's biomass particles."""
    ages, xs, ds, ts = [], [], [], []
    for t, pvtp in snapshots(run, "particles"):
        mat = particle_array(pvtp, "material", "Int32")
        sel = mat == material
        if not sel.any():
            continue
        birth = particle_array(pvtp, "birth_time")[sel]
        m0 = particle_array(pvtp, "initial_wood_mass")[sel]
        left = particle_array(pvtp, "cellulose_mass")[sel] + particle_array(pvtp, "active_mass")[sel]
        d = particle_array(pvtp, "diameter")[sel] / particle_array(pvtp, "initial_diameter")[sel]
        ages.append(t - birth)
        xs.append(1.0 - left / m0)
        ds.append(d)
        ts.append(particle_array(pvtp, "temperature")[sel])
    if not ages:
        return None
    age, x, d, tp = (np.concatenate(a) for a in (ages, xs, ds, ts))
    nb = int(math.ceil(age.max() / bin_s)) + 1
    k = np.minimum((age / bin_s).astype(int), nb - 1)
    count = np.bincount(k, minlength=nb)
    ok = count > 0

    def mean(v):
        return np.bincount(k, weights=v, minlength=nb)[ok] / count[ok]

    centre = (np.arange(nb) + 0.5)[ok] * bin_s
    return {"age_s": centre, "count": count[ok], "conversion": mean(x), "d_over_d0": mean(d),
            "temperature_k": mean(tp), "samples": int(age.size)}


def first_age(h, level):
    i = np.nonzero(h["conversion"] >= level)[0]
    return float(h["age_s"][i[0]]) if i.size else math.nan


def summarize(run, material, since, bin_s):
    b = read_budget(run)
    if b is None:
        raise SystemExit(f"{run}/budget.csv: no such file (a reactive run writes it)")
    last = -1
    out = {"run": run, "time_s": float(b["time_s"][last]), "fed_kg": float(b["fed_kg"][last])}
    conv = 1.0 - b["unconverted_1"][last]
    for k in ("char", "tar", "gas"):
        out[f"yield_{k}_fed"] = float(b[f"yield_{k}_1"][last])
        out[f"yield_{k}"] = float(b[f"yield_{k}_1"][last] / conv) if conv > 0 else math.nan
    out["unconverted_fed"] = float(b["unconverted_1"][last])
    if since is not None:
        i0 = int(np.searchsorted(b["time_s"], since))
        if i0 < len(b["time_s"]) - 1:
            basis = b["initial_solid_kg"] + b["fed_kg"]
            converted = basis * (1.0 - b["unconverted_1"])
            dc = converted[last] - converted[i0]
            for k in ("char", "tar", "gas"):
                prod = basis * b[f"yield_{k}_1"]
                out[f"yield_{k}_since"] = float((prod[last] - prod[i0]) / dc) if dc > 0 else math.nan
            out["since_s"] = float(b["time_s"][i0])
    n, mean_rt = exits(run, material)
    out["exited"] = n
    out["mean_residence_s"] = mean_rt
    h = conversion_history(run, material, bin_s)
    if h is not None:
        out["samples"] = h["samples"]
        out["age_x50_s"] = first_age(h, 0.5)
        out["age_x90_s"] = first_age(h, 0.9)
        out["age_x99_s"] = first_age(h, 0.99)
        i = np.nonzero(h["conversion"] >= 0.99)[0]
        out["d_over_d0_converted"] = float(h["d_over_d0"][i[0]]) if i.size else math.nan
    return out, b, h


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--paper-pattern", type=int, nargs="*", default=[],
                    help="the paper's shrinkage pattern of each run (1-4), for the comparison")
    ap.add_argument("--material", type=int, default=1, help="the biomass material index (1)")
    ap.add_argument("--since", type=float, help="also the yields of what converted after T (s)")
    ap.add_argument("--bin", type=float, default=0.05, help="age bin (s) of the history (0.05)")
    ap.add_argument("--png", help="draw the histories into this file")
    ap.add_argument("--json", help="write the numbers as JSON lines")
    a = ap.parse_args()
    rows = []
    for i, run in enumerate(a.runs):
        s, b, h = summarize(run, a.material, a.since, a.bin)
        pat = a.paper_pattern[i] if i < len(a.paper_pattern) else None
        rows.append((s, b, h, pat))
        print(f"{run}: t = {s['time_s']:.3f} s, fed {s['fed_kg']:.4g} kg, "
              f"unconverted {s['unconverted_fed']:.4f} of the fed")
        line = "  yields per kg converted: char {yield_char:.4f}  tar {yield_tar:.4f}  gas {yield_gas:.4f}"
        print(line.format(**s))
        if "since_s" in s:
            print("  converted after {since_s:.2f} s: char {yield_char_since:.4f}  tar "
                  "{yield_tar_since:.4f}  gas {yield_gas_since:.4f}".format(**s))
        print(f"  exited {s['exited']} biomass particles, mean residence {s['mean_residence_s']:.3f} s")
        if h is not None:
            print(f"  conversion 50/90/99 % at age {s['age_x50_s']:.3f} / {s['age_x90_s']:.3f} / "
                  f"{s['age_x99_s']:.3f} s ({s['samples']} particle samples); d/d0 there "
                  f"{s['d_over_d0_converted']:.4f}")
        if pat in PAPER:
            c, t, g, rt, _ = PAPER[pat]
            print(f"  paper, pattern {pat}: char {c:.4f}  tar {t:.4f}  gas {g:.4f}, mean residence "
                  f"{rt:.2f} s, pyrolysis complete in about 1 s")
    if a.json:
        with open(a.json, "w") as f:
            for s, _, _, pat in rows:
                f.write(json.dumps(dict(s, paper_pattern=pat)) + "\n")
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 3, figsize=(14, 4.2))
        for s, b, h, pat in rows:
            name = os.path.basename(os.path.normpath(s["run"]))
            if h is not None:
                ax[0].plot(h["age_s"], h["conversion"], label=f"{name}: conversion")
                ax[0].plot(h["age_s"], h["d_over_d0"], "--", label=f"{name}: d/d0")
                ax[1].plot(h["age_s"], h["temperature_k"], label=name)
            for k, st in (("char", ":"), ("tar", "-"), ("gas", "--")):
                ax[2].plot(b["time_s"], b[f"yield_{k}_1"], st, label=f"{name}: {k}")
        ax[0].set_xlabel("age since fed (s)")
        ax[0].set_title("biomass conversion and d/d0 (snapshot means)")
        ax[1].set_xlabel("age since fed (s)")
        ax[1].set_ylabel("T_p (K)")
        ax[1].set_title("biomass temperature")
        ax[2].set_xlabel("time (s)")
        ax[2].set_title("yields per kg fed (budget.csv)")
        for x in ax:
            x.grid(alpha=0.3)
            x.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(a.png, dpi=110)
        print(f"wrote {a.png}")


if __name__ == "__main__":
    main()
