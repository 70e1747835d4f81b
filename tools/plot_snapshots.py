#!/usr/bin/python3
"""Instantaneous gas volume fraction of a run, from its VTK gas snapshots (vtk/fluid.pvd), and
a bubble count over time.

usage: tools/plot_snapshots.py RUN [--times T1 T2 ...] [--out PNG] [--csv CSV]
                               [--bubble-eps 0.8] [--dense-eps 0.6]

Panels: ε_f averaged over the depth (y), x across, z up to the highest bed surface shown, at
the requested times (default: 8 evenly spread snapshots). The bubble count is per snapshot:
connected regions (4-neighbour, in the depth-averaged x-z map) of cells with ε_f above
--bubble-eps that lie in the bed, i.e. with a cell denser than --dense-eps somewhere above them
in the same column. That is what "a bubble" means in a bubbling bed; the freeboard above the
surface and a gap under a lifted plug that spans the width both count as well. The CSV (time,
bubbles, bubble_cells, bed_surface_m) gives the whole series.
Reads the .vtr pieces itself (raw appended data, zlib blocks as pyrobed writes them): numpy
and matplotlib only.
"""
import argparse
import os
import re
import struct
import sys
import xml.etree.ElementTree as ET
import zlib

import numpy as np


def read_appended(path, name, dtype="Float64"):
    """(header, values, components) of DataArray `name` in a VTK XML file written by pyrobed
    (raw appended data, zlib blocks)."""
    raw = open(path, "rb").read()
    head_end = raw.index(b"<AppendedData")
    header = raw[:head_end].decode("latin-1")
    m = re.search(r'<DataArray type="%s" Name="%s"[^>]*offset="(\d+)"' % (dtype, re.escape(name)),
                  header)
    if m is None:
        raise SystemExit(f"{path}: no array {name}")
    comps = re.search(r'Name="%s"(?: NumberOfComponents="(\d+)")?' % re.escape(name), header)
    ncomp = int(comps.group(1) or 1)
    start = raw.index(b"_", head_end) + 1 + int(m.group(1))
    nblocks, block, last = struct.unpack_from("<QQQ", raw, start)
    sizes = struct.unpack_from("<%dQ" % nblocks, raw, start + 24)
    pos = start + 24 + 8 * nblocks
    data = bytearray()
    for s in sizes:
        data += zlib.decompress(raw[pos:pos + s])
        pos += s
    np_type = {"Float64": "<f8", "Int32": "<i4", "Int64": "<i8", "UInt64": "<u8"}[dtype]
    return header, np.frombuffer(bytes(data), dtype=np_type), ncomp


def read_vtr_array(path, name):
    """(extent, values) of cell array `name` in one .vtr piece written by pyrobed."""
    header, vals, ncomp = read_appended(path, name)
    extent = [int(v) for v in re.search(r'<Piece Extent="([^"]+)"', header).group(1).split()]
    nx, ny, nz = extent[1] - extent[0], extent[3] - extent[2], extent[5] - extent[4]
    return extent, vals.reshape(nz, ny, nx, ncomp)[..., 0] if ncomp > 1 else vals.reshape(nz, ny, nx)


def domain_mm(run):
    """(x extent, z extent) of the domain in mm, from RUN/case.toml (domain.lo_m, hi_m)."""
    text = open(os.path.join(run, "case.toml")).read()
    def vec(key):
        m = re.search(r"^%s\s*=\s*\[([^\]]+)\]" % key, text, re.M)
        return [float(v) for v in m.group(1).split(",")]
    lo, hi = vec("lo_m"), vec("hi_m")
    return 1e3 * (hi[0] - lo[0]), 1e3 * (hi[2] - lo[2])


def read_field(pvtr, name):
    """Cell field `name` (nz, ny, nx) of one .pvtr, assembled from its pieces."""
    root = ET.parse(pvtr).getroot()
    grid = root.find("PRectilinearGrid")
    whole = [int(v) for v in grid.get("WholeExtent").split()]
    nx, ny, nz = whole[1] - whole[0], whole[3] - whole[2], whole[5] - whole[4]
    field = np.full((nz, ny, nx), np.nan)
    for piece in grid.findall("Piece"):
        ext, vals = read_vtr_array(os.path.join(os.path.dirname(pvtr), piece.get("Source")), name)
        field[ext[4]:ext[5], ext[2]:ext[3], ext[0]:ext[1]] = vals
    if np.isnan(field).any():
        raise SystemExit(f"{pvtr}: the pieces do not cover the grid")
    return field


def read_snapshot(pvtr):
    """Depth-averaged ε_f (nz, nx) of one .pvtr."""
    return read_field(pvtr, "eps_f").mean(axis=1)


def bubbles(e, bubble_eps, dense_eps):
    """Bubble regions of a depth-averaged map e[z, x] (see the module doc)."""
    nz, nx = e.shape
    dense_above = np.zeros_like(e, dtype=bool)
    for i in range(nx):
        seen = False
        for k in range(nz - 1, -1, -1):
            dense_above[k, i] = seen
            seen = seen or e[k, i] < dense_eps
    mask = (e > bubble_eps) & dense_above
    label = np.zeros(e.shape, dtype=int)
    count = 0
    for k in range(nz):
        for i in range(nx):
            if not mask[k, i] or label[k, i]:
                continue
            count += 1
            stack = [(k, i)]
            label[k, i] = count
            while stack:
                a, b = stack.pop()
                for da, db in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                    p, q = a + da, b + db
                    if 0 <= p < nz and 0 <= q < nx and mask[p, q] and not label[p, q]:
                        label[p, q] = count
                        stack.append((p, q))
    return count, int(mask.sum())


def surface_layer(e, dense_eps):
    """Highest layer with a cell denser than dense_eps (-1 if none)."""
    rows = np.where((e < dense_eps).any(axis=1))[0]
    return int(rows[-1]) if rows.size else -1


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("--times", type=float, nargs="*")
    ap.add_argument("--out")
    ap.add_argument("--csv")
    ap.add_argument("--bubble-eps", type=float, default=0.8)
    ap.add_argument("--dense-eps", type=float, default=0.6)
    a = ap.parse_args()
    pvd = os.path.join(a.run, "vtk", "fluid.pvd")
    if not os.path.exists(pvd):
        sys.exit(f"{pvd}: no gas snapshots (set output.vtk_every in a scene with a gas phase)")
    frames = [(float(d.get("timestep")), os.path.join(a.run, "vtk", d.get("file")))
              for d in ET.parse(pvd).getroot().iter("DataSet")]
    frames = [f for f in frames if os.path.exists(f[1])]
    if not frames:
        sys.exit(f"{pvd}: none of the listed snapshots exist")
    series = []
    for t, f in frames:
        e = read_snapshot(f)
        n, cells = bubbles(e, a.bubble_eps, a.dense_eps)
        series.append((t, n, cells, surface_layer(e, a.dense_eps)))
    csv = a.csv or os.path.join(a.run, "analysis", "bubbles.csv")
    os.makedirs(os.path.dirname(csv), exist_ok=True)
    with open(csv, "w") as out:
        out.write("time,bubbles,bubble_cells,surface_layer\n")
        for t, n, cells, s in series:
            out.write(f"{t:.6g},{n},{cells},{s}\n")
    print(f"{len(series)} snapshots, t = {series[0][0]:.4g} .. {series[-1][0]:.4g} s: "
          f"bubble count per snapshot (min/mean/max) {min(s[1] for s in series)} / "
          f"{np.mean([s[1] for s in series]):.2f} / {max(s[1] for s in series)} -> {csv}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    times = a.times or [frames[int(round(q))][0]
                        for q in np.linspace(0, len(frames) - 1, min(8, len(frames)))]
    chosen = [min(frames, key=lambda f: abs(f[0] - t)) for t in times]
    maps = [read_snapshot(f) for _, f in chosen]
    lx, lz = domain_mm(a.run)
    nz = maps[0].shape[0]
    top = min(nz, max(surface_layer(m, a.dense_eps) for m in maps) + 8)
    ztop = lz * top / nz
    fig, axes = plt.subplots(1, len(maps) + 1, figsize=(1.3 * len(maps) + 4, 4.8),
                             gridspec_kw={"width_ratios": [1] * len(maps) + [3]})
    for ax, (t, _), m in zip(axes, chosen, maps):
        im = ax.imshow(m[:top], origin="lower", cmap="viridis_r", vmin=0.35, vmax=1.0,
                       extent=[0, lx, 0, ztop], aspect="equal")
        ax.set_title(f"{t:.3f} s", fontsize=9)
        ax.set_xticks([0, round(lx)])
        ax.set_xlabel("x (mm)", fontsize=8)
    axes[0].set_ylabel("z (mm)")
    for ax in axes[1:len(maps)]:
        ax.set_yticklabels([])
    fig.colorbar(im, ax=list(axes[:len(maps)]), label="ε_f (depth average)", shrink=0.6,
                 location="bottom", pad=0.12)
    ts = [s[0] for s in series]
    axes[-1].plot(ts, [s[1] for s in series], "k.-", ms=3)
    axes[-1].set_xlabel("t (s)")
    axes[-1].yaxis.tick_right()
    axes[-1].yaxis.set_label_position("right")
    axes[-1].set_ylabel("bubbles")
    axes[-1].set_title(f"ε_f > {a.bubble_eps} under a cell < {a.dense_eps}", fontsize=9)
    png = a.out or os.path.join(a.run, "analysis", "snapshots.png")
    fig.savefig(png, dpi=120, bbox_inches="tight")
    print(f"figure -> {png}")


if __name__ == "__main__":
    main()
