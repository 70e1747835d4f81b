#!/usr/bin/python3
"""Regression references of the paper beds' short runs (docs/verification.md, "Regression
references").

Runs one case of CASES through the command line at 1 rank and reduces its end state to a few
hundred numbers: particle-state moments from the final checkpoint (mean, rms, min, max per
component of position, velocity, spin, temperature, masses, ...), gas field moments (mean, rms,
min, max of p, eps_f, u, T, Y), the bed pressure-drop series of the analysis and the last row of
budget.csv (reacting cases). Each number carries a scale (the largest magnitude of the data it was
reduced from, or of its budget unit) and is compared with tests/data/regression/NAME.csv as

    |value - reference| <= TOLERANCE[NAME] * scale.

The tolerance is set above what a change of round-off does and below any change of results.
A round-off change is measured by the same runs at 2, 3 and 4 ranks instead of 1 (which
reorders every floating-point sum: contact forces, deposition, halo sums, the pressure solver's
dot products; printed by --compare-ranks, table in docs/verification.md): at most 7e-12 of the
scale for the two CI beds and the hot cellulose, 1.5e-9 for the reactive demo bed, whose settled
sand is in dense contact (the contact forces amplify a perturbation fastest). A build that rounds
differently is of the same class: the portable ci preset (no -march: no FMA contraction) against
references from the native release build moves no quantity by more than 5.3e-11 of its scale
(5.3e-9 for the reactive demo bed), inside the tolerances, 1e-8 and 1e-7, by 19x or more; while
a change of results is far larger: the gas viscosity changed by 1e-6 relative moves 71 of
the cold bed's 126 quantities beyond 1e-8 and 27 of the reactive bed's 178 beyond 1e-7, the
largest by 1e-5 of their scale. The step counts are short on
purpose: DEM contacts amplify a round-off perturbation exponentially, so after some thousand
steps in a dense bed a round-off difference becomes O(1) and no tolerance separates it from a
change.

usage: regression.py PYROBED WORKDIR NAME [--write] [--compare-ranks MPIEXEC] [--set KEY=VALUE]
  --write            store the run's numbers as the reference (tools/regenerate_regression.py)
  --set KEY=VALUE    an extra case override (never with --write): ctest regression_detects_change
                     changes the gas viscosity by 1e-6 relative and expects the comparison to fail
  --compare-ranks M  also run at 2, 3 and 4 ranks (mpiexec M) and print the largest change
                     against 1 rank (the measure of a round-off change)
"""
import csv
import math
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

TOLERANCE = {"coldflow_ci": 1e-8, "thermal_ci": 1e-8, "reactive_feed": 1e-7, "hot_cellulose": 1e-8}
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(ROOT, "tests", "data", "regression")
COMMON = ["--set", "checkpoint.every_hours=0", "--set", "output.vtk_every=0",
          "--set", "output.thermo_every=100", "--set", "analysis.sample_every=50",
          "--set", "analysis.window_steps=500"]
# name -> (case file, DEM steps, overrides)
CASES = {
    # the paper's cold bed, reduced (11,424 sand particles, 20 x 4 x 40 cells)
    "coldflow_ci": ("cases/hu2019/coldflow_ci.toml", 2000, []),
    # ... with heat (773 K bed, gas temperature, convection and conduction)
    "thermal_ci": ("cases/hu2019/thermal_ci.toml", 2000, []),
    # the reactive demo bed with feeding from t = 0: 773 K cellulose fed at 1 g/s into the hot
    # sand, pyrolysing, shrinking, tar cracking (as continuation_pyrolysis_np3_k1)
    "reactive_feed": ("cases/demo/demo.toml", 500,
                      ["feeders[0].start_time_s=0.0", "feeders[0].temperature_k=773.0",
                       "feeders[0].mass_flow_kg_s=1e-3"]),
    # 490 cellulose particles at 773 K pyrolysing in N2 (no contacts): yields and gas species
    "hot_cellulose": ("cases/reacting/hot_cellulose.toml", 2000, []),
}
PARTICLE_FIELDS = ["position", "velocity", "angular_velocity", "force", "temperature", "mass",
                   "radius", "cellulose_mass", "active_mass", "char_mass", "reaction_heat",
                   "heat_convection", "heat_contact", "gas_volume_fraction"]


def run_case(pyrobed, work, name, ranks=1, mpiexec=None):
    case, steps, sets = CASES[name]
    out = os.path.join(work, f"{name}_np{ranks}")
    shutil.rmtree(out, ignore_errors=True)
    cmd = [pyrobed, "run", os.path.join(ROOT, case), "--out", out, "--overwrite",
           "--set", f"time.steps={steps}"] + COMMON
    for s in sets:
        cmd += ["--set", s]
    if mpiexec:
        cmd = [mpiexec, "--oversubscribe", "-np", str(ranks)] + cmd + ["--analysis-ranks", "0"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"FAILED ({res.returncode}): {' '.join(cmd)}\n{res.stdout}\n{res.stderr}")
    return quantities(out, steps)


def moments(prefix, values, out):
    """mean, rms, min, max per component, each with the data's largest magnitude as scale."""
    values = values.reshape(values.shape[0], -1)
    scale = float(np.abs(values).max()) if values.size else 0.0
    for c in range(values.shape[1]):
        v = values[:, c]
        tag = f"{prefix}[{c}]" if values.shape[1] > 1 else prefix
        out[f"{tag}.mean"] = (float(v.mean()), scale)
        out[f"{tag}.rms"] = (float(np.sqrt((v * v).mean())), scale)
        out[f"{tag}.min"] = (float(v.min()), scale)
        out[f"{tag}.max"] = (float(v.max()), scale)


def quantities(run_dir, steps):
    out = {}
    ckpt = os.path.join(run_dir, "checkpoints", f"checkpoint_{steps:012d}.h5")
    with h5py.File(ckpt, "r") as f:
        ids = f["particles/id"][()]
        out["particles.count"] = (float(len(ids)), float(len(ids)))
        for name in PARTICLE_FIELDS:
            if name in f["particles"]:
                moments("particles." + name, f["particles/" + name][()], out)
        for name in sorted(f["gas"]):
            if name.endswith("_index") or name.endswith("_prev") or name.startswith("precond"):
                continue
            moments("gas." + name, f["gas/" + name][()], out)
    with open(os.path.join(run_dir, "analysis", "bed_pressure_drop.csv")) as f:
        rows = list(csv.DictReader(f))
    dp = [float(r["pressure_drop_pa"]) for r in rows]
    for r, v in zip(rows, dp):
        out[f"bed_pressure_drop[step {r['step']}]"] = (v, max(abs(x) for x in dp))
    budget = os.path.join(run_dir, "budget.csv")
    if os.path.exists(budget):
        with open(budget) as f:
            last = list(csv.DictReader(f))[-1]
        columns = [k for k in last if k not in ("step", "time_s", "origin_time_s", "origin_step")]
        unit = lambda k: k.rsplit("_", 1)[-1]  # kg, j or 1
        scales = {}
        for k in columns:
            scales[unit(k)] = max(scales.get(unit(k), 0.0), abs(float(last[k])))
        for k in columns:
            out[f"budget.{k}"] = (float(last[k]), scales[unit(k)])
    return out


def reference_path(name):
    return os.path.join(DATA, f"{name}.csv")


def write_reference(name, q):
    os.makedirs(DATA, exist_ok=True)
    case, steps, sets = CASES[name]
    with open(reference_path(name), "w", newline="") as f:
        f.write(f"# {case}, {steps} DEM steps at 1 rank{', ' if sets else ''}{' '.join(sets)}; "
                f"written by tools/regenerate_regression.py\n")
        w = csv.writer(f)
        w.writerow(["quantity", "value", "scale"])
        for k in sorted(q):
            w.writerow([k, repr(q[k][0]), repr(q[k][1])])
    print(f"{reference_path(name)}: {len(q)} quantities")


def read_reference(name):
    with open(reference_path(name)) as f:
        rows = csv.DictReader(line for line in f if not line.startswith("#"))
        return {r["quantity"]: (float(r["value"]), float(r["scale"])) for r in rows}


def deviation(value, ref, scale):
    diff = abs(value - ref)
    if scale > 0:
        return diff / scale
    return 0.0 if diff == 0 else math.inf


def compare(name, got, ref):
    """Prints every quantity that changed beyond the tolerance; returns the number of failures."""
    fails = 0
    for k in sorted(set(ref) - set(got)):
        print(f"{name}: {k}: in the reference, not produced by the run")
        fails += 1
    for k in sorted(set(got) - set(ref)):
        print(f"{name}: {k}: produced by the run, not in the reference (regenerate?)")
        fails += 1
    compared, worst = 0, (0.0, "")
    for k in sorted(set(got) & set(ref)):
        value, ref_value, scale = got[k][0], ref[k][0], ref[k][1]
        dev = deviation(value, ref_value, scale)
        compared += 1
        worst = max(worst, (dev, k))
        if not dev <= TOLERANCE[name]:
            print(f"{name}: {k} changed: {ref_value!r} -> {value!r} ({dev:.3g} of its scale "
                  f"{scale:.6g}; tolerance {TOLERANCE[name]:g})")
            fails += 1
    print(f"{name}: {compared} quantities compared with {reference_path(name)}, largest change "
          f"{worst[0]:.3g} of scale ({worst[1]}), tolerance {TOLERANCE[name]:g}: {fails} failures")
    if compared == 0:
        print(f"{name}: nothing compared")
        fails += 1
    return fails


def main(argv):
    extra = [argv[i + 1] for i, a in enumerate(argv) if a == "--set"]
    args = [a for a in argv if not a.startswith("--") and a not in extra]
    pyrobed, work, name = args[:3]
    os.makedirs(work, exist_ok=True)
    if extra:
        if "--write" in argv:
            sys.exit("--set and --write: a reference is written from the case as listed only")
        case, steps, sets = CASES[name]
        CASES[name] = (case, steps, sets + extra)
    got = run_case(pyrobed, work, name)
    if "--write" in argv:
        write_reference(name, got)
        return 0
    fails = compare(name, got, read_reference(name))
    if "--compare-ranks" in argv:
        mpiexec = argv[argv.index("--compare-ranks") + 1]
        for ranks in (2, 3, 4):
            other = run_case(pyrobed, work, name, ranks, mpiexec)
            worst = max((deviation(other[k][0], got[k][0], got[k][1]), k) for k in got)
            print(f"{name}: {ranks} ranks against 1: largest change {worst[0]:.3g} of scale "
                  f"({worst[1]})")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
