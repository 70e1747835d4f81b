#!/usr/bin/python3
"""The settled reference bed of the benchmarks: check it, regenerate it, convert it for LAMMPS.

bench/data/settled_bed.csv.gz is the bed that bench/dem_reference (scene dense-bed),
bench/coldflow, bench/run_service and bench/thermal start from: 84,456 sand spheres
(d = 520 µm, ρ = 2649 kg/m³) at rest under gravity in the closed box 38.1 x 5 x 80 mm; one line
"x,y,z" per sphere in metres ('#' starts a comment). It is the lattice-collapse scene
(bench/dem_reference/lattice_collapse.toml, the twin of lammps/dem_reference_scene.lammps) run
until the bed is at rest.

  settled_bed.py check [FILE]
      checks a bed (default: the committed one) against the figures below; exit 1 if any fails.
  settled_bed.py make [--with pyrobed|lammps] [--steps N] [--ranks P] [--work DIR] [--out FILE]
      regenerates it: the lattice-collapse scene for N steps (default 500,000 = 0.5 s) with
      pyrobed (default; positions and velocities from its final checkpoint) or LAMMPS (lmp), then
      checks the result (and, from pyrobed, that the bed is at rest: RMS speed <= 0.01 m/s)
      before writing FILE (default WORK/settled_bed.csv.gz; pass
      --out bench/data/settled_bed.csv.gz to replace the committed bed). The collapse is chaotic: a new bed is a different bed with the same statistics, so
      benchmark figures are comparable only on the same file (the committed one).
  settled_bed.py lammps-data [FILE] OUT
      writes the bed as a LAMMPS data file (atom_style sphere, ids in file order; the
      coordinates copied as written) for lammps/dem_dense_scene.lammps.

Checks (figures of the committed bed in brackets; bounds are wide enough for any settled
lattice collapse of this scene and narrow enough to catch a bed still falling, or one packed by
another law):
  - 84,456 spheres, every centre inside the box;
  - bed height H = 2 <z> (the height of a uniform bed with the same centroid) in 53-58 mm [55.26];
  - packing fraction N (π/6) d³ / (A H) in 0.57-0.61 [0.591] (random close packing is 0.64,
    random loose ~0.55-0.60 with friction; the collapse with μ = 0.1 packs near the upper end);
  - no sphere above 60 mm (a sphere thrown off the bed) [55.6 mm];
  - largest pair overlap and wall overlap below 1 % of d [0.23 %, 0.24 %]: the weight of the
    column compresses k_n = 1600 N/m springs by ~0.1 % of d; a bed that is still moving, or a
    lattice that did not collapse, fails the height, packing or overlap bounds.
numpy and scipy (for the pair overlaps), plus h5py for `make --with pyrobed`.
"""
import argparse
import gzip
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
DEFAULT_BED = os.path.join(HERE, "settled_bed.csv.gz")
SCENE_CASE = os.path.join(REPO, "bench", "dem_reference", "lattice_collapse.toml")
SCENE_LAMMPS = os.path.join(REPO, "bench", "dem_reference", "lammps", "dem_reference_scene.lammps")

N_SPHERES = 84456
D = 5.2e-4  # m
RHO = 2649.0  # kg/m3
BOX_LO = (0.0, 0.0, 0.0)
BOX_HI = (0.0381, 0.005, 0.08)
HEIGHT_RANGE = (0.053, 0.058)  # m, H = 2 <z>
PACKING_RANGE = (0.57, 0.61)
TOP_MAX = 0.060  # m
OVERLAP_MAX = 0.01  # of d
RMS_SPEED_MAX = 0.01  # m/s: at rest (the collapse starts at σ_v = 0.1 m/s, falls at ~1 m/s);
# the RMS, not the largest speed, so that a few rattlers in their cages do not fail a bed at rest


def open_text(path):
    return gzip.open(path, "rt") if path.endswith(".gz") else open(path)


def read_rows(path):
    """The data lines of a bed file as lists of three coordinate strings (as written)."""
    rows = []
    with open_text(path) as f:
        for line in f:
            t = line.split("#", 1)[0].strip()
            if t:
                v = [s.strip() for s in t.split(",")]
                if len(v) < 3:
                    raise SystemExit(f"{path}: line '{t}' has {len(v)} values, expected x,y,z")
                rows.append(v[:3])
    return rows


def check(path, quiet=False):
    """Checks the bed in `path`; prints one line per figure; returns True if all pass."""
    import numpy as np
    from scipy.spatial import cKDTree

    x = np.array(read_rows(path), dtype=float)
    lo, hi = np.array(BOX_LO), np.array(BOX_HI)
    area = (hi[0] - lo[0]) * (hi[1] - lo[1])
    n = len(x)
    results = []

    def figure(name, value, ok, bound):
        results.append(ok)
        if not quiet:
            print(f"  {'ok  ' if ok else 'FAIL'} {name}: {value} (allowed {bound})")

    figure("spheres", n, n == N_SPHERES, f"{N_SPHERES}")
    if n == 0:
        return False
    inside = bool(np.all((x > lo) & (x < hi)))
    figure("centres inside the box", inside, inside, "True")
    height = 2.0 * float(x[:, 2].mean())
    figure("bed height 2<z> (mm)", f"{height * 1e3:.2f}",
           HEIGHT_RANGE[0] <= height <= HEIGHT_RANGE[1],
           f"{HEIGHT_RANGE[0] * 1e3:g}-{HEIGHT_RANGE[1] * 1e3:g}")
    packing = n * np.pi / 6 * D**3 / (area * height)
    figure("packing fraction", f"{packing:.4f}", PACKING_RANGE[0] <= packing <= PACKING_RANGE[1],
           f"{PACKING_RANGE[0]}-{PACKING_RANGE[1]}")
    top = float(x[:, 2].max())
    figure("highest centre (mm)", f"{top * 1e3:.2f}", top <= TOP_MAX, f"<= {TOP_MAX * 1e3:g}")
    pairs = cKDTree(x).query_pairs(D, output_type="ndarray")
    gap = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1) if len(pairs) else np.array([D])
    pair_overlap = float((D - gap).max()) / D
    figure("largest pair overlap (% of d)", f"{100 * pair_overlap:.3f}",
           pair_overlap < OVERLAP_MAX, f"< {100 * OVERLAP_MAX:g}")
    wall = float(np.maximum(D / 2 - (x - lo), D / 2 - (hi - x)).max()) / D
    figure("largest wall overlap (% of d)", f"{100 * max(wall, 0.0):.3f}", wall < OVERLAP_MAX,
           f"< {100 * OVERLAP_MAX:g}")
    if not quiet:
        print(f"  ({len(pairs)} touching pairs: {2 * len(pairs) / n:.2f} contacts per sphere)")
    return all(results)


def write_bed(path, positions, comment):
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "wt") as f:
        f.write(f"# x,y,z (m); d = {D} m for all; {comment}\n")
        for p in positions:
            f.write(f"{p[0]:.9e},{p[1]:.9e},{p[2]:.9e}\n")


def lammps_data(path, out):
    """The bed as a LAMMPS data file for lammps/dem_dense_scene.lammps (read_data)."""
    rows = read_rows(path)
    with open(out, "w") as f:
        f.write("settled bed for pyrobed dense-bed scene\n\n")
        f.write(f"{len(rows)} atoms\n1 atom types\n\n")
        for a, name in enumerate("xyz"):
            f.write(f"{BOX_LO[a]} {BOX_HI[a]} {name}lo {name}hi\n")
        f.write("\nAtoms # sphere\n\n")
        for i, r in enumerate(rows, 1):
            f.write(f"{i} 1 5.2e-4 2649.0 {r[0]} {r[1]} {r[2]}\n")
    return len(rows)


def mpi_env():
    env = dict(os.environ)
    if os.geteuid() == 0:
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return env


def launcher(ranks):
    if ranks == 1:
        return []
    mpirun = shutil.which("mpirun")
    if not mpirun:
        raise SystemExit("mpirun not found on PATH; needed for --ranks > 1")
    return [mpirun, "--oversubscribe", "-np", str(ranks)]


def make_with_pyrobed(args):
    import h5py
    import numpy as np

    run = os.path.join(args.work, "pour")
    cmd = launcher(args.ranks) + [
        args.pyrobed, "run", SCENE_CASE, "--out", run, "--overwrite",
        "--set", f"time.steps={args.steps}", "--set", "output.vtk_every=0",
        "--set", f"output.thermo_every={max(1, args.steps // 20)}",
        "--set", "checkpoint.every_hours=0"]
    print("$ " + " ".join(cmd), flush=True)
    if subprocess.run(cmd, env=mpi_env()).returncode != 0:
        raise SystemExit("pyrobed run failed")
    final = os.path.join(run, "checkpoints", f"checkpoint_{args.steps:012d}.h5")
    with h5py.File(final, "r") as f:
        order = np.argsort(f["particles/id"][()])
        x = f["particles/position"][()][order]
        v = f["particles/velocity"][()][order]
    s = np.linalg.norm(v, axis=1)
    speed = float(np.sqrt(np.mean(s**2)))
    print(f"final checkpoint {final}: RMS speed {speed:.3g} m/s, largest {float(s.max()):.3g} m/s")
    return x, speed, f"pyrobed, bench/dem_reference/lattice_collapse.toml, {args.steps} steps"


def make_with_lammps(args):
    lmp = shutil.which(args.lammps)
    if not lmp:
        raise SystemExit(f"LAMMPS binary '{args.lammps}' not found (Debian package lammps)")
    dump = os.path.join(args.work, "settled.dump")
    driver = os.path.join(args.work, "settle.lammps")
    with open(driver, "w") as f:
        f.write(f"# the lattice-collapse scene run to rest, then its positions\n"
                f"include {SCENE_LAMMPS}\n"
                f"write_dump all custom {dump} id x y z modify sort id format float %.9e\n")
    cmd = launcher(args.ranks) + [lmp, "-in", driver, "-var", "steps", str(args.steps),
                                  "-log", os.path.join(args.work, "log.lammps")]
    print("$ " + " ".join(cmd), flush=True)
    if subprocess.run(cmd, env=mpi_env(), cwd=args.work).returncode != 0:
        raise SystemExit("LAMMPS run failed")
    x = []
    with open(dump) as f:
        lines = f.read().splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS")) + 1
    for line in lines[start:]:
        x.append([float(s) for s in line.split()[1:4]])
    return x, None, f"LAMMPS, bench/dem_reference/lammps/dem_reference_scene.lammps, {args.steps} steps"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    c = sub.add_parser("check", help="check a bed file")
    c.add_argument("file", nargs="?", default=DEFAULT_BED)
    m = sub.add_parser("make", help="regenerate the bed (pour and settle), check it, write it")
    m.add_argument("--with", dest="code", choices=["pyrobed", "lammps"], default="pyrobed")
    m.add_argument("--steps", type=int, default=500000, help="time steps of 1 µs (default 500000)")
    m.add_argument("--ranks", type=int, default=1)
    m.add_argument("--pyrobed", default=os.path.join(REPO, "build", "app", "pyrobed"))
    m.add_argument("--lammps", default="lmp")
    m.add_argument("--work", default=os.path.join(REPO, "runs", "settled_bed"),
                   help="work directory (default runs/settled_bed in the repository)")
    m.add_argument("--out", default=None, help="bed file to write (default WORK/settled_bed.csv.gz)")
    l = sub.add_parser("lammps-data", help="write a bed as a LAMMPS data file")
    l.add_argument("file", nargs="?", default=DEFAULT_BED)
    l.add_argument("out")
    args = ap.parse_args()

    if args.command == "check":
        print(f"{args.file}:")
        return 0 if check(args.file) else 1
    if args.command == "lammps-data":
        n = lammps_data(args.file, args.out)
        print(f"{args.out}: {n} atoms")
        return 0
    args.work = os.path.abspath(args.work)
    os.makedirs(args.work, exist_ok=True)
    x, speed, origin = (make_with_pyrobed if args.code == "pyrobed" else make_with_lammps)(args)
    out = args.out or os.path.join(args.work, "settled_bed.csv.gz")
    candidate = os.path.join(args.work, "candidate.csv.gz")
    write_bed(candidate, x, origin)
    print(f"{candidate}:")
    ok = check(candidate)
    if speed is not None:
        at_rest = speed <= RMS_SPEED_MAX
        print(f"  {'ok  ' if at_rest else 'FAIL'} RMS speed (m/s): {speed:.3g} "
              f"(allowed <= {RMS_SPEED_MAX})")
        ok = ok and at_rest
    if not ok:
        print(f"not settled or not the reference scene: {out} not written "
              "(run longer with --steps, or see the failed figures)")
        return 1
    shutil.move(candidate, out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
