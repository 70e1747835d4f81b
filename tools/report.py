#!/usr/bin/python3
"""The paper's figures and tables of a reactive run (`pyrobed report RUN`; docs/report.md).

usage: tools/report.py RUN [--out DIR] [--pattern N] [--since T]

Reads RUN/analysis/analysis.h5 (rewritten atomically at every window close, so a run that is
still going gives its last complete state), RUN/budget.csv and RUN/case.toml, and writes into
DIR (default RUN/report/) a PNG and a CSV per figure and table, and report.md listing them with
the paper's values (Hu et al. 2019; PHYSICS.md §4) beside the run's:

- table4.csv: char, tar and gas yields per kg converted and per kg fed (budget.csv), the mean
  residence time at exit (residence_time_distribution), the conduction and convection shares of
  the heat the biomass received (heat_rates), the age at which the mean conversion reaches 99 %
  (residence_profile).
- fig04_diameter: d/d0 and d against age (residence_profile totals).
- fig06_rtd: the residence-time PDF at exit of the biomass, with its mean.
- fig08_yields: yields against time (budget.csv).
- fig10_temperature_conversion: T_p and conversion against age.
- fig11_heating: heat rates by mechanism (convection, contact, particle-fluid-particle) against age.
- fig12_rates: the rates of the primary reaction, tar and char+gas formation against age.
- fig05_velocity: mean vertical velocity and drag force against height per material
  (material_height_profile; the drag panel when the run's records carry drag_force).
- fig09_tar_field, fig09_tar_cracking: depth-averaged time-averaged Y_tar and cracking rate.
- fig13_biomass_height: biomass solid fraction and k2 (tar) rate against height.
- table5.csv, table5.png: the mean dense-bed residence of the biomass (dense_bed_residence)
  beside the paper's for the four patterns.
- fig07_residence_exit_x, fig07_residence_feed_position: residence time at exit against the
  exit x and the feed position (exit_position_residence; along analysis.feed_position_axis): the
  2D histogram as an image, the mean per x bin on top.
A figure whose task the run does not have (an older build's run, or Table 5 without
analysis.dense_bed_height_m) is left out and report.md names it. h5py, numpy and matplotlib
(Debian's python3-h5py, python3-matplotlib): /usr/bin/python3.
"""
import argparse
import csv
import math
import os
import sys
import tomllib

import numpy as np

# PHYSICS.md §4: char, tar, gas (Table 4), mean residence s (Fig. 6), dense-bed residence s
# (Table 5) per shrinkage pattern; conversion complete at about 1 s; heat 33 % conduction
PAPER = {1: (0.0227, 0.8147, 0.1627, 2.28, 1.472), 2: (0.0233, 0.8125, 0.1643, 2.32, 1.243),
         3: (0.0231, 0.8112, 0.1657, 2.32, 1.269), 4: (0.0233, 0.8129, 0.1638, 3.20, 1.174)}
PAPER_PYROLYSIS_S = 1.0
PAPER_CONDUCTION_SHARE = 0.33


def fail(msg):
    raise SystemExit(f"pyrobed report: {msg}")


def read_case(run):
    path = os.path.join(run, "case.toml")
    if not os.path.exists(path):
        fail(f"{path}: no such file (is {run} a run directory?)")
    with open(path, "rb") as f:
        return tomllib.load(f)


def biomass_index(case):
    names = [m["name"] for m in case.get("materials", [])]
    ch = case.get("chemistry", {})
    name = ch.get("reactive_material")
    if ch.get("model", "none") == "none" or name not in names:
        fail("the run has no reacting material ([chemistry] model = \"pyrolysis\"); "
             "the report draws the pyrolysis statistics")
    return names.index(name), name


def shrinkage_pattern(case):
    p = case.get("chemistry", {}).get("shrinkage", {}).get("pattern")
    return int(p) if p is not None else None


def read_budget(run):
    path = os.path.join(run, "budget.csv")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    head, body = rows[0], rows[1:]
    return {h: np.array([float(r[k]) for r in body]) for k, h in enumerate(head)}


class Since:
    """A task group's totals over the windows that begin at or after `t0` (s): recombined from the
    per-window datasets (means weighted by their counts or sample numbers), or the group's own
    exact totals when every window is taken."""

    def __init__(self, group, t0, dt, exits=None):
        self.g, self.exits, self.attrs = group, exits, group.attrs
        begin = group["step_begin"][:] * dt
        self.w = begin >= t0 if t0 is not None else np.ones(begin.shape, bool)
        self.all = bool(self.w.all())
        self.n_windows = int(self.w.sum())

    def __getitem__(self, name):
        g, w = self.g, self.w
        if self.all or not name.startswith("total_"):
            return g[name][()]
        base = name[len("total_"):]
        nsamp = g["n_samples"][:][w].astype(float)
        if base == "count":
            return g["count"][:][w].sum(axis=0)
        if base == "exited":
            return self["total_count"].sum(axis=-1)
        if base == "pdf":
            c = self["total_count"][..., :-1].astype(float)
            nb, hi = int(g.attrs["rtd_bins"]), float(g.attrs["rtd_max"])
            n = self["total_count"].sum(axis=-1, keepdims=True).astype(float)
            with np.errstate(invalid="ignore", divide="ignore"):
                return c / (n * hi / nb)
        if base == "mean" and self.exits is not None:  # the RTD mean from the exits task
            c = self.exits["count"][:][w].astype(float)
            m = np.nan_to_num(self.exits["mean_residence_time"][:][w])
            with np.errstate(invalid="ignore", divide="ignore"):
                return (c * m).sum(axis=0) / c.sum(axis=0)
        src = base[len("mean_"):] if base.startswith("mean_") else base
        per_window = g[base][:][w] if base in g else g["mean_" + src][:][w]
        if base.startswith("mean_") and "count" in g and g["count"].shape == g[base].shape:
            weight = g["count"][:][w].astype(float)  # means over particles
        else:  # per-sample quantities (fields, fractions, rates per volume)
            weight = nsamp.reshape((-1,) + (1,) * (per_window.ndim - 1))
            weight = np.broadcast_to(weight, per_window.shape)
        ok = np.isfinite(per_window)
        with np.errstate(invalid="ignore", divide="ignore"):
            return (np.where(ok, per_window, 0) * weight).sum(axis=0) / (weight * ok).sum(axis=0)


def window_mask(group, t0, dt):
    """The windows of a task group that begin at or after t0 (s; None: all)."""
    begin = group["step_begin"][:] * dt
    return begin >= t0 if t0 is not None else np.ones(begin.shape, bool)


def weighted_mean(count, mean):
    """Over the windows (axis 0): the mean of per-window means weighted by their counts (NaN
    where no window has a count)."""
    c = count.astype(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return (c * np.nan_to_num(mean)).sum(axis=0) / c.sum(axis=0)


def table5_and_fig07(f, since, dt, mat, mat_name, paper, pattern, out, plt, figure, made, lines):
    """Table 5 (dense_bed_residence) and Fig. 7 (exit_position_residence) of the biomass: the
    tasks' exact totals, or with --since recombined from the windows (counts summed, means
    weighted by their counts)."""
    db = f["dense_bed_residence"] if "dense_bed_residence" in f else None
    if db is not None:
        w = window_mask(db, since, dt)
        if since is None:
            crossed = int(db["total_crossed"][mat])
            never = int(db["total_never_crossed"][mat])
            mean = float(db["total_mean"][mat])
            sd = math.sqrt(max(float(db["total_variance"][mat]), 0.0)) if crossed else math.nan
            hist = db["total_count"][mat]
        else:
            crossed = int(db["crossed"][:][w][:, mat].sum())
            never = int(db["never_crossed"][:][w][:, mat].sum())
            mean = float(weighted_mean(db["crossed"][:][w][:, mat], db["mean"][:][w][:, mat]))
            sd = math.nan  # the per-window variances are not kept
            hist = db["count"][:][w][:, mat].sum(axis=0)
        p = paper[4] if paper else math.nan
        height = float(db.attrs["dense_bed_height"])
        # dense_bed_escapes: the same counted when the particles leave the dense bed
        es = f["dense_bed_escapes"] if "dense_bed_escapes" in f else None
        escaped, escape_mean = 0, math.nan
        if es is not None:
            we = window_mask(es, since, dt)
            escaped = int(es["crossed"][:][we][:, mat].sum())
            escape_mean = float(weighted_mean(es["crossed"][:][we][:, mat],
                                              es["mean"][:][we][:, mat]))
        write_csv(os.path.join(out, "table5.csv"),
                  ["quantity", "run", "paper"],
                  [["mean_dense_bed_residence_s", "std_dense_bed_residence_s", "crossed",
                    "exited_never_crossed", "dense_bed_height_m", "escapes_mean_s", "escaped"],
                   [mean, sd, crossed, never, height, escape_mean, escaped],
                   [p, math.nan, "", "", "", p, ""]])
        made.append("table5.csv")
        fig, ax = plt.subplots(figsize=(4.5, 3.6))
        pats = [1, 2, 3, 4]
        ax.bar([x - 0.2 for x in pats], [PAPER[k][4] for k in pats], width=0.4, color="0.6",
               label="paper (Table 5)")
        if crossed > 0 and pattern in PAPER:
            ax.bar([pattern + 0.2], [mean], width=0.2, color="C0",
                   label=f"run, at exit ({crossed})")
        if escaped > 0 and pattern in PAPER:
            ax.bar([pattern + 0.4], [escape_mean], width=0.2, color="C1",
                   label=f"run, at escape ({escaped})")
        ax.set_xticks(pats)
        ax.set_xlabel("shrinkage pattern")
        ax.set_ylabel("mean dense-bed residence (s)")
        ax.set_title("Table 5: mean residence in the dense bed")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "table5.png"), dpi=110)
        plt.close(fig)
        made.append("table5.png")
        nb, hi = int(db.attrs["rtd_bins"]), float(db.attrs["rtd_max"])
        lines += ["", f"Table 5 (`table5.csv`, `table5.png`): mean residence of the biomass in "
                  f"the dense bed (below z = {height} m, `analysis.dense_bed_height_m`), over the "
                  f"{crossed} exited particles that rose above it ({never} exited without): "
                  f"{mean:.4g} s" + (f"; paper {paper[4]} s" if paper else "") +
                  (f"; over the {escaped} particles that rose above it, counted as they did "
                   f"(dense_bed_escapes): {escape_mean:.4g} s" if es is not None else "") + "; the "
                  f"histogram ({nb} bins on [0, {hi}) s + overflow): {list(map(int, hist))}.",
                  ""]
    ep = f["exit_position_residence"] if "exit_position_residence" in f else None
    if ep is None:
        return
    w = window_mask(ep, since, dt)
    tc = ep["rt_center"][:]
    nk = len(tc)
    t_hi = float(ep.attrs["rtd_max"])
    feed_axis = ep.attrs["feed_axis"]
    feed_axis = feed_axis.decode() if isinstance(feed_axis, bytes) else str(feed_axis)
    for where, label, centre, lo, hi in (
            ("exit", "x at exit", ep["x_center"][:], ep.attrs["x_min"], ep.attrs["x_max"]),
            ("feed", f"{feed_axis} at feeding", ep["feed_center"][:], ep.attrs["feed_min"],
             ep.attrs["feed_max"])):
        nx, lo, hi = len(centre), float(lo), float(hi)
        if since is None:
            h = ep[f"total_{where}_histogram"][mat]  # [nx, nk + 1]
            n = ep[f"total_{where}_count"][mat]
            m = ep[f"total_{where}_mean"][mat]
        else:
            h = ep[f"{where}_histogram"][:][w][:, mat].sum(axis=0)
            n = ep[f"{where}_count"][:][w][:, mat].sum(axis=0)
            m = weighted_mean(ep[f"{where}_count"][:][w][:, mat], ep[f"{where}_mean"][:][w][:, mat])

        def draw(ax, h=h, m=m, n=n, label=label, centre=centre, lo=lo, hi=hi):
            im = ax.imshow(h[:, :nk].T, origin="lower", aspect="auto", cmap="Blues",
                           extent=(lo, hi, 0.0, t_hi), interpolation="nearest")
            plt.colorbar(im, ax=ax, label=f"{mat_name} particles per bin")
            ok = n > 0
            ax.plot(centre[ok], m[ok], "o-", color="C3", label="mean per bin")
            ax.set_xlim(lo, hi)
            ax.set_ylim(0.0, t_hi)
            ax.set_xlabel(f"{label} (m)")
            ax.set_ylabel("residence time at exit (s)")
        ii, kk = np.meshgrid(range(nx), range(nk + 1), indexing="ij")
        rt_lo = np.concatenate([tc - 0.5 * t_hi / nk, [t_hi]])
        figure(f"fig07_residence_{where}_{'x' if where == 'exit' else 'position'}",
               f"Fig. 7: residence time against {label} ({int(n.sum())} exits)", draw,
               ["position_center_m", "rt_lo_s", "count", "bin_count", "bin_mean_s"],
               [centre[ii.ravel()], rt_lo[kk.ravel()], h.ravel(), n[ii.ravel()],
                m[ii.ravel()]])


def write_csv(path, header, columns):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for row in zip(*columns):
            w.writerow([repr(float(v)) if isinstance(v, (float, np.floating)) else v for v in row])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("--out", help="output directory (default RUN/report)")
    ap.add_argument("--since", type=float,
                    help="statistics of the windows that begin at or after T (s) only, e.g. "
                         "after the feed has run long enough for steady yields (default: all)")
    ap.add_argument("--pattern", type=int, choices=[1, 2, 3, 4],
                    help="the paper's shrinkage pattern to compare with (default: the case's "
                         "chemistry.shrinkage.pattern)")
    a = ap.parse_args()
    try:
        import h5py
        import matplotlib
    except ImportError as e:
        fail(f"{e}; install python3-h5py python3-matplotlib (Debian) and run /usr/bin/python3")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = a.run
    case = read_case(run)
    mat, mat_name = biomass_index(case)
    pattern = a.pattern or shrinkage_pattern(case)
    paper = PAPER.get(pattern)
    h5path = os.path.join(run, "analysis", "analysis.h5")
    if not os.path.exists(h5path):
        fail(f"{h5path}: no such file (the run has not closed an analysis window yet)")
    out = a.out or os.path.join(run, "report")
    os.makedirs(out, exist_ok=True)
    budget = read_budget(run)
    lines = [f"# Report of `{run}`", ""]
    made = []

    with h5py.File(h5path, "r") as f:
        dt = float(case["time"]["dt_s"])

        def task(name, **kw):
            return Since(f[name], a.since, dt, **kw) if name in f else None
        rp = task("residence_profile")
        rtd = task("residence_time_distribution",
                   exits=f["exits"] if "exits" in f else None)
        hr = task("heat_rates")
        t4 = {}
        # yields
        if budget is not None and len(budget["time_s"]):
            conv = 1.0 - budget["unconverted_1"][-1]
            t4["time_s"] = budget["time_s"][-1]
            for k in ("char", "tar", "gas"):
                t4[f"yield_{k}_fed"] = budget[f"yield_{k}_1"][-1]
                t4[f"yield_{k}"] = budget[f"yield_{k}_1"][-1] / conv if conv > 0 else math.nan
            t4["unconverted_fed"] = budget["unconverted_1"][-1]
        if rtd is not None:
            t4["exited"] = int(rtd["total_exited"][mat])
            t4["mean_residence_s"] = float(rtd["total_mean"][mat])
        if hr is not None:
            q = {k: float(np.sum(hr[f"sum_{k}"][hr.w][:, mat]))
                 for k in ("convection", "contact", "pfp")}
            total = sum(q.values())
            t4["share_convection"] = q["convection"] / total if total else math.nan
            t4["share_conduction"] = (q["contact"] + q["pfp"]) / total if total else math.nan
        age = conv_age = None
        if rp is not None:
            n = rp["total_count"][:-1]
            ok = n > 0
            age = rp["age_center"][:-1][ok]
            x = rp["total_mean_conversion"][:-1][ok]
            i = np.nonzero(x >= 0.99)[0]
            conv_age = float(age[i[0]]) if i.size else math.nan
            t4["age_converted_99_s"] = conv_age
        keys = sorted(t4)
        paper_of = {}
        if paper:
            paper_of = {"yield_char": paper[0], "yield_tar": paper[1], "yield_gas": paper[2],
                        "mean_residence_s": paper[3], "age_converted_99_s": PAPER_PYROLYSIS_S,
                        "share_conduction": PAPER_CONDUCTION_SHARE,
                        "share_convection": 1 - PAPER_CONDUCTION_SHARE}
        write_csv(os.path.join(out, "table4.csv"), ["quantity", "run", "paper"],
                  [keys, [t4[k] for k in keys], [paper_of.get(k, math.nan) for k in keys]])
        made.append("table4.csv")
        if a.since is not None and rp is not None:
            lines += [f"Statistics of the {rp.n_windows} analysis windows from t = {a.since} s "
                      "on; yields: the budget's last line.", ""]
        lines += [f"Biomass: material {mat} (`{mat_name}`); paper comparison: "
                  + (f"shrinkage pattern {pattern}" if paper else "none (no preset pattern)"), "",
                  "| quantity | run | paper |", "|---|---|---|"]
        for k in keys:
            p = paper_of.get(k)
            lines.append(f"| {k} | {t4[k]:.4g} | {'' if p is None else f'{p:.4g}'} |")
        lines.append("")

        def figure(name, title, draw, header, columns, panels=1, size=None):
            # panels > 1: draw gets the list of axes side by side, the title goes above them;
            # size: (width, height) in inches instead of the default
            fig, axes = plt.subplots(1, panels, squeeze=False, figsize=size or (
                6 * panels if panels > 1 else 6, 4.2))
            axes = list(axes[0])
            draw(axes if panels > 1 else axes[0])
            (fig.suptitle if panels > 1 else axes[0].set_title)(title)
            for ax in axes:
                ax.grid(alpha=0.3)
                if ax.get_legend_handles_labels()[0]:
                    ax.legend(fontsize=8)
            fig.tight_layout()
            fig.savefig(os.path.join(out, name + ".png"), dpi=110)
            plt.close(fig)
            write_csv(os.path.join(out, name + ".csv"), header, columns)
            made.append(name + ".png")
            lines.append(f"- `{name}.png`, `{name}.csv`: {title}")

        if rp is not None and age is not None and age.size:
            ok = rp["total_count"][:-1] > 0
            tm = {k: rp[f"total_mean_{k}"][:-1][ok] for k in (
                "diameter", "d_over_d0", "conversion", "temperature", "rate_primary", "rate_tar",
                "rate_char_gas", "heat_convection", "heat_contact", "heat_pfp")}
            cnt = rp["total_count"][:-1][ok]

            def f4(ax):
                ax.plot(age, tm["d_over_d0"], label="d/d0")
                ax.set_xlabel("residence time (age since fed), s")
                ax.set_ylabel("d/d0")
            figure("fig04_diameter", "Fig. 4: diameter against residence time", f4,
                   ["age_s", "samples", "d_over_d0", "diameter_m"],
                   [age, cnt, tm["d_over_d0"], tm["diameter"]])

            def f10(ax):
                ax.plot(age, tm["temperature"], label="T_p (K)")
                ax.set_xlabel("residence time, s")
                ax.set_ylabel("T_p (K)")
                ax2 = ax.twinx()
                ax2.plot(age, tm["conversion"], "C1", label="conversion")
                ax2.set_ylabel("conversion")
                if paper:
                    ax2.axvline(PAPER_PYROLYSIS_S, color="k", ls=":", label="paper: complete ≈ 1 s")
                ax2.legend(fontsize=8, loc="center right")
            figure("fig10_temperature_conversion", "Fig. 10: temperature and conversion", f10,
                   ["age_s", "samples", "temperature_k", "conversion_1"],
                   [age, cnt, tm["temperature"], tm["conversion"]])

            def f11(ax):
                for k, lab in (("heat_convection", "convection"), ("heat_contact", "contact"),
                               ("heat_pfp", "particle-fluid-particle")):
                    ax.plot(age, tm[k], label=lab)
                ax.set_xlabel("residence time, s")
                ax.set_ylabel("heat rate per particle (W)")
            figure("fig11_heating", "Fig. 11: heat rates by mechanism", f11,
                   ["age_s", "samples", "convection_w", "contact_w", "pfp_w"],
                   [age, cnt, tm["heat_convection"], tm["heat_contact"], tm["heat_pfp"]])

            def f12(ax):
                for k, lab in (("rate_primary", "k1: cellulose → active"),
                               ("rate_tar", "k2: active → tar"),
                               ("rate_char_gas", "k3: active → char + gas")):
                    ax.plot(age, tm[k], label=lab)
                ax.set_xlabel("residence time, s")
                ax.set_ylabel("rate per particle (kg/s)")
            figure("fig12_rates", "Fig. 12: reaction rates against residence time", f12,
                   ["age_s", "samples", "rate_primary_kg_s", "rate_tar_kg_s", "rate_char_gas_kg_s"],
                   [age, cnt, tm["rate_primary"], tm["rate_tar"], tm["rate_char_gas"]])
        if rtd is not None and int(rtd["total_exited"][mat]) > 0:
            nb, hi = int(rtd.attrs["rtd_bins"]), float(rtd.attrs["rtd_max"])
            centre = (np.arange(nb) + 0.5) * hi / nb
            pdf = rtd["total_pdf"][mat]
            mean = float(rtd["total_mean"][mat])

            def f6(ax):
                ax.bar(centre, pdf, width=hi / nb, alpha=0.7, label=f"run (mean {mean:.2f} s)")
                ax.axvline(mean, color="C0")
                if paper:
                    ax.axvline(paper[3], color="k", ls=":", label=f"paper mean {paper[3]} s")
                ax.set_xlabel("residence time at exit, s")
                ax.set_ylabel("PDF (1/s)")
            figure("fig06_rtd", "Fig. 6: residence-time distribution at exit", f6,
                   ["rt_center_s", "pdf_1_s", "count"], [centre, pdf, rtd["total_count"][mat][:-1]])
        mhp = task("material_height_profile")
        if mhp is not None:
            z = mhp["z_center"][:]
            names = [m["name"] for m in case.get("materials", [])]

            # the drag panel: the mean vertical drag on a particle (the coupling's drag_force,
            # without the pressure-gradient force), in runs whose records carry it
            gas = case.get("gas", {}).get("model", "none") != "none"
            drag = gas and "total_mean_drag_z" in mhp.g

            def f5(axes):
                ax_v, ax_d = (axes[0], axes[1]) if drag else (axes, None)
                for m, nm in enumerate(names):
                    ok = mhp["total_count"][m] > 0
                    ax_v.plot(mhp["total_mean_vz"][m][ok], z[ok], label=nm)
                    if drag:
                        ax_d.plot(mhp["total_mean_drag_z"][m][ok], z[ok], label=nm)
                for ax, what in ((ax_v, "mean vertical velocity (m/s)"),
                                 (ax_d, "mean vertical drag force per particle (N)")):
                    if ax is None:
                        continue
                    ax.axvline(0, color="k", lw=0.5)
                    ax.set_xlabel(what)
                    ax.set_ylabel("height (m)")
            cols = [z]
            head = ["z_m"] + [f"vz_{nm}_m_s" for nm in names]
            for m in range(len(names)):
                cols.append(mhp["total_mean_vz"][m])
            if drag:
                head += [f"drag_z_{nm}_n" for nm in names]
                for m in range(len(names)):
                    cols.append(mhp["total_mean_drag_z"][m])
            figure("fig05_velocity", "Fig. 5: vertical velocity " + ("and drag " if drag else "") +
                   "against height per material", f5, head, cols, panels=2 if drag else 1)

            def f13(ax):
                ax.plot(mhp["total_solid_fraction"][mat], z, label=f"{mat_name} solid fraction")
                ax.set_xlabel("biomass solid fraction")
                ax.set_ylabel("height (m)")
                ax2 = ax.twiny()
                ax2.plot(mhp["total_rate_tar"][mat], z, "C1", label="k2 rate (kg/m³/s)")
                ax2.set_xlabel("k2 rate: active → tar (kg/m³/s)")
                ax2.legend(fontsize=8, loc="lower right")
            figure("fig13_biomass_height", "Fig. 13: biomass concentration and k2 rate", f13,
                   ["z_m", "solid_fraction_1", "rate_tar_kg_m3_s", "rate_primary_kg_m3_s"],
                   [z, mhp["total_solid_fraction"][mat], mhp["total_rate_tar"][mat],
                    mhp["total_rate_primary"][mat]])
        tf = task("tar_field")
        if tf is not None and tf["total_y_tar_mean"].size:
            xc, zc = tf["x_center"][:], tf["z_center"][:]
            y = np.nanmean(tf["total_y_tar_mean"][:], axis=1)  # [k, i], depth-averaged
            r = np.nanmean(tf["total_tar_cracking_mean"][:], axis=1)

            def xz_map(field, cmap, label):
                # a column 18 times as tall as wide: x is stretched (the paper's Fig. 9 too)
                def draw(ax):
                    im = ax.pcolormesh(xc * 1e3, zc * 1e3, field, shading="nearest", cmap=cmap)
                    plt.colorbar(im, ax=ax, label=label)
                    ax.set_xlabel("x (mm, stretched)")
                    ax.set_ylabel("z (mm)")
                    ax.xaxis.set_major_locator(plt.MaxNLocator(3))
                    ax.title.set_fontsize(9)
                return draw
            f9 = xz_map(y, "viridis", "time-averaged Y_tar")
            kk, ii = np.meshgrid(range(len(zc)), range(len(xc)), indexing="ij")
            figure("fig09_tar_field", "Fig. 9: time-averaged Y_tar", f9,
                   ["x_m", "z_m", "y_tar_1", "tar_cracking_kg_m3_s"],
                   [xc[ii.ravel()], zc[kk.ravel()], y.ravel(), r.ravel()], size=(3.6, 7.0))

            f9b = xz_map(r, "magma", "tar cracking (kg/m³/s)")
            figure("fig09_tar_cracking", "Fig. 9: time-averaged tar cracking", f9b,
                   ["x_m", "z_m", "tar_cracking_kg_m3_s"],
                   [xc[ii.ravel()], zc[kk.ravel()], r.ravel()], size=(3.6, 7.0))
        table5_and_fig07(f, a.since, dt, mat, mat_name, paper, pattern, out, plt, figure, made,
                         lines)
        if budget is not None and len(budget["time_s"]) > 1:
            def f8(ax):
                for k in ("char", "tar", "gas"):
                    ax.plot(budget["time_s"], budget[f"yield_{k}_1"], label=k)
                ax.plot(budget["time_s"], budget["unconverted_1"], "k--", label="not yet converted")
                if paper:
                    for v, c in zip(paper[:3], ("C0", "C1", "C2")):
                        ax.axhline(v, color=c, ls=":", lw=0.8)
                ax.set_xlabel("time, s")
                ax.set_ylabel("per kg of biomass fed")
            figure("fig08_yields", "Fig. 8: product yields against time (paper: dotted)", f8,
                   ["time_s", "char_1", "tar_1", "gas_1", "unconverted_1"],
                   [budget["time_s"], budget["yield_char_1"], budget["yield_tar_1"],
                    budget["yield_gas_1"], budget["unconverted_1"]])
        missing = [what for what, t in (
            ("Table 5 (dense-bed residence; needs analysis.dense_bed_height_m)",
             "dense_bed_residence"),
            ("Fig. 7 (residence against feed and exit position)", "exit_position_residence"))
            if t not in f]
        if "material_height_profile" in f and "total_mean_drag_z" not in f["material_height_profile"]:
            missing.append("the drag half of Fig. 5 (the run's records have no drag_force)")
    if missing:
        lines += ["", "Not drawn for this run (its analysis lacks what they need): " +
                  "; ".join(missing) + "."]
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {len(made)} files and report.md into {out}")
    for m in made:
        print("  " + m)


if __name__ == "__main__":
    main()
