#!/usr/bin/python3
"""`pyrobed report` on a short run of the reactive demo (tests/reacting/CMakeLists.txt).

usage: check_report.py PYROBED RUN COLD_CASE

Runs `pyrobed report RUN --out RUN/report_test` and checks: every figure the run's tasks allow
is written as PNG and CSV (Fig. 5 with its drag columns); table4.csv's yields per kg converted equal budget.csv's last line
recomputed here (yield / (1 - unconverted), 1e-12 relative: one division each); its conversion
and heat shares lie in [0, 1] and add to 1; fig08's CSV has every budget line; table5.csv and
the two Fig. 7 files count the biomass exits of the exits task, and each x bin's count equals
its row of the 2D histogram. Then a run directory whose case has no chemistry: exit code 2 and a
message that says why.
"""
import csv
import math
import os
import shutil
import subprocess
import sys
import tempfile

pyrobed, run, cold_case = sys.argv[1:4]
out = os.path.join(run, "report_test")
shutil.rmtree(out, ignore_errors=True)
r = subprocess.run([pyrobed, "report", run, "--out", out], capture_output=True, text=True)
print(r.stdout, r.stderr)
assert r.returncode == 0, r.returncode
expected = ["table4.csv", "report.md"] + [f"{n}.{e}" for n in (
    "fig04_diameter", "fig05_velocity", "fig08_yields", "fig10_temperature_conversion",
    "fig11_heating", "fig12_rates") for e in ("png", "csv")]
for name in expected:
    path = os.path.join(out, name)
    assert os.path.exists(path) and os.path.getsize(path) > 100, f"missing or empty: {name}"
# the age profiles: the run's 20 ms of feeding in 1 ms bins (analysis.age_max_s = 0.04)
with open(os.path.join(out, "fig10_temperature_conversion.csv")) as f:
    prof = list(csv.DictReader(f))
assert len(prof) >= 10, len(prof)
# (1 - (cellulose + active) / m0: round-off below 0 before any char forms)
assert all(-1e-14 <= float(p["conversion_1"]) <= 1 for p in prof)
assert float(prof[-1]["temperature_k"]) > float(prof[0]["temperature_k"])  # the fed grains heat

# Fig. 5: velocity and drag against height per material (the demo has a gas: the drag panel)
with open(os.path.join(out, "fig05_velocity.csv")) as f:
    f5 = list(csv.DictReader(f))
drag_cols = [k for k in f5[0] if k.startswith("drag_z_")]
assert len(drag_cols) >= 2, list(f5[0])
assert any(math.isfinite(float(r[k])) and float(r[k]) != 0 for r in f5 for k in drag_cols), \
    "no drag in fig05_velocity.csv"

with open(os.path.join(run, "budget.csv")) as f:
    rows = list(csv.DictReader(f))
last = rows[-1]
table = {r["quantity"]: float(r["run"]) for r in csv.DictReader(open(os.path.join(out, "table4.csv")))}
conv = 1.0 - float(last["unconverted_1"])
assert 0 < conv < 1, conv
checked = 0
for k in ("char", "tar", "gas"):
    want = float(last[f"yield_{k}_1"]) / conv
    got = table[f"yield_{k}"]
    assert abs(got - want) <= 1e-12 * abs(want), (k, got, want)
    checked += 1
assert checked == 3
s = table["share_convection"] + table["share_conduction"]
assert 0 <= table["share_convection"] <= 1 and abs(s - 1) < 1e-12, s
with open(os.path.join(out, "fig08_yields.csv")) as f:
    n = sum(1 for _ in f) - 1
assert n == len(rows), (n, len(rows))

# Table 5 and Fig. 7 (dense_bed_residence, exit_position_residence; the demo sets
# analysis.dense_bed_height_m): the counts agree with the exits task's for the biomass (material
# 1), and each x bin's count with its row of the 2D histogram
with open(os.path.join(run, "analysis", "exits.csv")) as f:
    exited = sum(int(r["count"]) for r in csv.DictReader(f) if r["material"] == "1")
t5 = {r["quantity"]: r["run"] for r in csv.DictReader(open(os.path.join(out, "table5.csv")))}
assert int(t5["crossed"]) + int(t5["exited_never_crossed"]) == exited, (t5, exited)
assert float(t5["dense_bed_height_m"]) == 0.016, t5
assert (int(t5["crossed"]) == 0) == math.isnan(float(t5["mean_dense_bed_residence_s"])), t5
assert os.path.getsize(os.path.join(out, "table5.png")) > 100
fig7 = 0
for where in ("exit_x", "feed_position"):
    name = f"fig07_residence_{where}"
    assert all(os.path.getsize(os.path.join(out, f"{name}.{e}")) > 100 for e in ("png", "csv"))
    with open(os.path.join(out, f"{name}.csv")) as f:
        rows7 = list(csv.DictReader(f))
    per_bin = {}
    for r in rows7:
        per_bin.setdefault(r["position_center_m"], [0, int(r["bin_count"])])[0] += int(r["count"])
    assert len(per_bin) == 20, len(per_bin)  # analysis.position_bins
    assert all(h == n for h, n in per_bin.values()), per_bin
    total = sum(n for _, n in per_bin.values())
    assert total <= exited and (where != "exit_x" or total == exited), (where, total, exited)
    fig7 += 1
assert fig7 == 2

# the feed positions are binned along z over the demo's port (z = 5-10 mm on the x_lo wall:
# analysis.feed_position_axis = "auto" takes z, the first of x, z, y no feeder face is normal to)
import h5py  # noqa: E402
with h5py.File(os.path.join(run, "analysis", "analysis.h5"), "r") as f:
    ep = f["exit_position_residence"].attrs
    axis = ep["feed_axis"].decode() if isinstance(ep["feed_axis"], bytes) else str(ep["feed_axis"])
    assert axis == "z" and ep["feed_min"] == 0.005 and ep["feed_max"] == 0.010, dict(ep)

# the same files from hand-filled totals (a copy of the run; in 40 ms no biomass exits): the
# report's Table 5 values and its Fig. 7 histogram and means are the injected ones, cell by cell
import h5py  # noqa: E402
import numpy as np  # noqa: E402
with tempfile.TemporaryDirectory() as d:
    fake = os.path.join(d, "run")
    shutil.copytree(run, fake, ignore=shutil.ignore_patterns("report_test*", "checkpoints"))
    rng = np.random.default_rng(7)
    with h5py.File(os.path.join(fake, "analysis", "analysis.h5"), "r+") as f:
        g = f["exit_position_residence"]
        shape = g["total_exit_histogram"].shape  # [M+1, nx, nk+1]
        injected = {}
        for where in ("exit", "feed"):
            h = np.zeros(shape, np.int64)
            h[1] = rng.integers(0, 9, size=shape[1:])
            n = h.sum(axis=2)
            m = np.where(n > 0, rng.uniform(0.5, 5.0, size=n.shape), np.nan)
            for k, v in (("histogram", h), ("count", n), ("mean", m)):
                del g[f"total_{where}_{k}"]
                g[f"total_{where}_{k}"] = v
            injected[where] = (h[1], n[1], m[1])
        db = f["dense_bed_residence"]
        for k, v in (("total_crossed", 37), ("total_never_crossed", 4), ("total_mean", 1.25),
                     ("total_variance", 0.09)):
            a = db[k][()]
            a[1] = v
            del db[k]
            db[k] = a
    r = subprocess.run([pyrobed, "report", fake, "--out", os.path.join(fake, "rep")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    t5 = {r["quantity"]: r["run"] for r in csv.DictReader(open(os.path.join(fake, "rep",
                                                                              "table5.csv")))}
    assert float(t5["mean_dense_bed_residence_s"]) == 1.25, t5
    assert abs(float(t5["std_dense_bed_residence_s"]) - 0.3) < 1e-15, t5
    assert int(t5["crossed"]) == 37 and int(t5["exited_never_crossed"]) == 4, t5
    cells = 0
    for where in ("exit", "feed"):
        h, n, m = injected[where]
        name = "fig07_residence_" + ("exit_x" if where == "exit" else "feed_position")
        with open(os.path.join(fake, "rep", name + ".csv")) as f:
            rows7 = list(csv.DictReader(f))
        assert len(rows7) == h.size, (len(rows7), h.shape)
        for j, r7 in enumerate(rows7):  # rows: x bin major, residence bin minor
            i, k = divmod(j, h.shape[1])
            assert int(r7["count"]) == h[i, k] and int(r7["bin_count"]) == n[i], (where, j)
            mm = float(r7["bin_mean_s"])
            assert (math.isnan(mm) and math.isnan(m[i])) or mm == m[i], (where, j)
            cells += 1
    assert cells == 2 * h.size

# --since: the totals recombined from the per-window datasets equal the tasks' exact totals when
# every window is taken (means weighted by counts or samples: a few roundings, 1e-13)
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import h5py  # noqa: E402
import numpy as np  # noqa: E402
import report  # noqa: E402
compared = 0
with h5py.File(os.path.join(run, "analysis", "analysis.h5"), "r") as f:
    for name in ("residence_profile", "material_height_profile", "tar_field",
                 "residence_time_distribution"):
        if name not in f:
            continue
        s = report.Since(f[name], 0.0, 1.0, exits=f["exits"] if "exits" in f else None)
        s.all = False  # force the recombination
        for k in f[name]:
            if not k.startswith("total_") or k in ("total_mean", "total_variance", "total_pdf"):
                continue
            want, got = f[name][k][()], s[k]
            ok = np.isfinite(want) if want.dtype.kind == "f" else np.ones(want.shape, bool)
            assert np.array_equal(ok, np.isfinite(got)), (name, k)
            err = np.abs(want[ok] - got[ok]) / np.maximum(np.abs(want[ok]), 1e-300)
            assert err.size == 0 or err.max() <= 1e-13, (name, k, err.max())
            compared += 1
assert compared >= 10, compared
r = subprocess.run([pyrobed, "report", run, "--out", out + "_since", "--since", "0.03"],
                   capture_output=True, text=True)
assert r.returncode == 0 and "windows from t = 0.03 s" in open(
    os.path.join(out + "_since", "report.md")).read(), r.stderr

with tempfile.TemporaryDirectory() as d:
    shutil.copy(cold_case, os.path.join(d, "case.toml"))
    r = subprocess.run([pyrobed, "report", d], capture_output=True, text=True)
    assert r.returncode == 2, r.returncode
    assert "no reacting material" in r.stderr + r.stdout, r.stderr
print(f"report: {len(expected)} files, yields agree with budget.csv, {compared} --since totals, "
      f"Table 5 and Fig. 7 consistent with {exited} biomass exits and with {cells} hand-filled "
      "cells, cold run refused")
