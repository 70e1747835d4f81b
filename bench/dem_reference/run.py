#!/usr/bin/python3
"""Side-by-side DEM throughput benchmark: pyrobed vs LAMMPS on the reference scenes.

For every scene and rank count this runs pyrobed (and LAMMPS, when `lmp` is on PATH) on the same
scene for the same number of steps, in this one invocation, and prints one JSON line per result on
stdout:

  {"scene": "lattice-collapse", "ranks": 1, "steps": 20000, "particles": 84456,
   "pyrobed_pps": 4.1e7, "lammps_pps": 2.0e7, "ratio": 2.05}

pps = particles x steps / loop wall time (particle-steps per second); ratio = pyrobed / LAMMPS.
Machine, commands, per-task timing tables and progress go to stderr; raw logs stay in --out.
Standard library only. See bench/README.md.
"""

import argparse
import gzip
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
LAMMPS_INPUTS = HERE / "lammps"  # the reference scenes as LAMMPS inputs
DEFAULT_BED = REPO / "bench" / "data" / "settled_bed.csv.gz"  # see bench/data/settled_bed.py
sys.path.insert(0, str(REPO / "bench" / "data"))
import settled_bed  # noqa: E402  (the bed's LAMMPS data file)

# scene name -> (pyrobed case file, LAMMPS input, needs the settled bed)
SCENES = {
    "lattice-collapse": ("lattice_collapse.toml", "dem_reference_scene.lammps", False),
    "dense-bed": ("dense_bed.toml", "dem_dense_scene.lammps", True),
}

LOOP_RE = re.compile(
    r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", re.M)


def err(*args):
    print(*args, file=sys.stderr, flush=True)


def fmt_sci(x, sig=4):
    """A float as short JSON-valid scientific notation: 41234567.0 -> 4.123e7."""
    mant, exp = f"{x:.{sig - 1}e}".split("e")
    if "." in mant:
        mant = mant.rstrip("0").rstrip(".")
    return f"{mant}e{int(exp)}"


def json_num(x, kind):
    if x is None:
        return "null"
    if kind == "sci":
        return fmt_sci(x)
    if kind == "ratio":
        return json.dumps(round(x, 3))
    return json.dumps(x)


def result_line(r):
    fields = [
        ("scene", json.dumps(r["scene"])),
        ("ranks", json_num(r["ranks"], "int")),
        ("steps", json_num(r["steps"], "int")),
        ("particles", json_num(r["particles"], "int")),
        ("pyrobed_pps", json_num(r["pyrobed_pps"], "sci")),
        ("lammps_pps", json_num(r["lammps_pps"], "sci")),
        ("ratio", json_num(r["ratio"], "ratio")),
    ]
    return "{" + ", ".join(f'"{k}": {v}' for k, v in fields) + "}"


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def capture(cmd, cwd=None):
    try:
        p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=60)
        return (p.stdout + p.stderr).strip()
    except (OSError, subprocess.SubprocessError):
        return ""


def machine_info(pyrobed, lmp):
    try:
        nproc = len(os.sched_getaffinity(0))
    except AttributeError:
        nproc = os.cpu_count()
    try:
        with open("/proc/loadavg") as f:
            load = " ".join(f.read().split()[:3])
    except OSError:
        load = "unknown"
    commit = capture(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"]) or "unknown"
    dirty = capture(["git", "-C", str(REPO), "status", "--porcelain", "--untracked-files=no"])
    info = {
        "host": os.uname().nodename,
        "nproc": nproc,
        "cpu_total": os.cpu_count(),
        "cpu_model": cpu_model(),
        "loadavg": load,
        "kernel": os.uname().release,
        "pyrobed": f"{pyrobed} ({capture([str(pyrobed), '--version']) or 'version unknown'})",
        "repo_commit": commit + (" (uncommitted changes in tracked files)" if dirty else ""),
        "lammps": lmp or "not used",
        "date": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
    }
    return info


def mpi_prefix(mpirun, ranks):
    if mpirun:
        return [mpirun, "--oversubscribe", "-np", str(ranks)]
    if ranks == 1:
        return []
    raise SystemExit("error: mpirun not found on PATH; needed for --ranks > 1")


def run_logged(cmd, cwd, stdout_path, env, commands):
    """Runs cmd with stdout+stderr to stdout_path; records it. Returns (rc, seconds)."""
    line = (f"cd {shlex.quote(str(cwd))} && " if cwd else "") + shlex.join(cmd)
    commands.append(line)
    err(f"$ {line}")
    t0 = time.monotonic()
    with open(stdout_path, "w") as out:
        p = subprocess.run(cmd, cwd=cwd, stdout=out, stderr=subprocess.STDOUT, env=env)
    return p.returncode, time.monotonic() - t0


def tail(path, n=20):
    try:
        lines = Path(path).read_text(errors="replace").splitlines()
    except OSError:
        return ""
    return "\n".join("    " + l for l in lines[-n:])


def gunzip_to(src, dst, commands):
    """Decompress src into dst, recording the equivalent shell command."""
    if not src.is_file():
        raise SystemExit(f"error: {src} not found (see --bed)")
    with gzip.open(src, "rb") as fi, open(dst, "wb") as fo:
        shutil.copyfileobj(fi, fo)
    commands.append(f"gunzip -c {shlex.quote(str(src))} > {shlex.quote(str(dst))}")
    return dst


def table_after(log_text, is_header):
    """The block of lines from the first header line (is_header(line)) to the next blank line."""
    lines = log_text.splitlines()
    for i, l in enumerate(lines):
        if is_header(l):
            out = []
            for t in lines[i:]:
                if not t.strip():
                    break
                out.append(t)
            return "\n".join(out)
    return None


def pyrobed_timing_table(log_text):
    """The per-task table at the end of pyrobed's log.txt."""
    return table_after(log_text, lambda l: l.startswith("task ") and "%total" in l)


def lammps_timing_table(log_text):
    """LAMMPS's MPI task timing breakdown."""
    return table_after(log_text, lambda l: l.startswith("Section |"))


BED_D = 5.2e-4      # settled_bed.csv.gz has x,y,z only; d and rho as in settled_bed.py
BED_RHO = 2649.0
BOX_LO = (0.0, 0.0, 0.0)
BOX_HI = (0.0381, 0.005, 0.08)


def write_clamped_bed(csv_in, csv_out, data_out, margin=1e-9):
    """Moves every centre at least radius + margin inside the six walls; writes the result as a
    CSV for pyrobed and as a LAMMPS data file (atom_style sphere, ids in CSV row order), so both
    codes start from the same positions. Returns (particles moved, largest move in m)."""
    r = BED_D / 2
    rows, moved, worst = [], 0, 0.0
    with open(csv_in) as f:
        for line in f:
            t = line.split("#", 1)[0].strip()
            if not t:
                continue
            x = [float(v) for v in t.split(",")[:3]]
            y = [min(max(x[a], BOX_LO[a] + r + margin), BOX_HI[a] - r - margin) for a in range(3)]
            dx = max(abs(y[a] - x[a]) for a in range(3))
            if dx > 0:
                moved += 1
                worst = max(worst, dx)
            rows.append(y)
    with open(csv_out, "w") as f:
        f.write(f"# settled bed clamped {margin} m inside the walls by bench/dem_reference/run.py\n")
        for y in rows:
            f.write(f"{y[0]:.12e},{y[1]:.12e},{y[2]:.12e}\n")
    with open(data_out, "w") as f:
        f.write("settled bed for pyrobed dense-bed scene, clamped inside the walls\n\n")
        f.write(f"{len(rows)} atoms\n1 atom types\n\n")
        for a, n in enumerate("xyz"):
            f.write(f"{BOX_LO[a]} {BOX_HI[a]} {n}lo {n}hi\n")
        f.write("\nAtoms # sphere\n\n")
        for i, y in enumerate(rows, 1):
            f.write(f"{i} 1 {BED_D} {BED_RHO} {y[0]:.12e} {y[1]:.12e} {y[2]:.12e}\n")
    return moved, worst


def parse_list(text, allowed=None, kind=str):
    items = [s.strip() for s in text.split(",") if s.strip()]
    if not items:
        raise argparse.ArgumentTypeError("empty list")
    out = []
    for s in items:
        if kind is int:
            try:
                v = int(s)
            except ValueError:
                raise argparse.ArgumentTypeError(f"'{s}' is not an integer")
            if v < 1:
                raise argparse.ArgumentTypeError(f"'{s}' must be at least 1")
            out.append(v)
        else:
            if allowed and s not in allowed:
                raise argparse.ArgumentTypeError(
                    f"unknown scene '{s}'; choose from {', '.join(allowed)}")
            out.append(s)
    return out


def positive_int(text):
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not an integer")
    if v < 1:
        raise argparse.ArgumentTypeError("must be at least 1")
    return v


def main():
    ap = argparse.ArgumentParser(
        description="pyrobed vs LAMMPS throughput on the reference DEM scenes "
                    "(one JSON line per scene and rank count on stdout).")
    ap.add_argument("--steps", type=positive_int, default=20000,
                    help="time steps per run (default 20000, as the reference scenes)")
    ap.add_argument("--ranks", type=lambda s: parse_list(s, kind=int), default=[1, 2],
                    help="comma-separated MPI rank counts (default 1,2)")
    ap.add_argument("--scenes", type=lambda s: parse_list(s, allowed=list(SCENES)),
                    default=list(SCENES),
                    help="comma-separated scenes (default lattice-collapse,dense-bed)")
    ap.add_argument("--pyrobed", default=str(REPO / "build" / "app" / "pyrobed"),
                    help="pyrobed binary (default build/app/pyrobed in the repository)")
    ap.add_argument("--lammps", default=None,
                    help="LAMMPS binary (default: lmp on PATH)")
    ap.add_argument("--no-lammps", action="store_true", help="run pyrobed only")
    ap.add_argument("--bed", default=str(DEFAULT_BED),
                    help="the settled bed of the dense-bed scene, gzipped CSV x,y,z in m "
                         "(default bench/data/settled_bed.csv.gz in the repository)")
    ap.add_argument("--clamp-bed", action="store_true",
                    help="dense-bed only: move the settled-bed centres that overlap a wall (up to "
                         "1.3 um) to touch it, for both codes, and report the scene as "
                         "dense-bed-clamped; a workaround while pyrobed rejects wall overlaps at "
                         "insertion. Not the reference scene.")
    ap.add_argument("--out", default=None,
                    help="directory for raw logs and results (default: a new temporary dir)")
    args = ap.parse_args()

    pyrobed = Path(args.pyrobed).resolve()
    if not (pyrobed.is_file() and os.access(pyrobed, os.X_OK)):
        raise SystemExit(f"error: pyrobed binary {pyrobed} not found or not executable "
                         "(build with: cmake --preset release && cmake --build build -j2)")
    lmp = None
    if not args.no_lammps:
        lmp = shutil.which(args.lammps or "lmp")
        if args.lammps and not lmp:
            raise SystemExit(f"error: LAMMPS binary {args.lammps} not found")
    bed = Path(args.bed).resolve()
    mpirun = shutil.which("mpirun")

    out = Path(args.out).resolve() if args.out else Path(tempfile.mkdtemp(prefix="pyrobed-bench-"))
    out.mkdir(parents=True, exist_ok=True)

    env = dict(os.environ)
    if os.geteuid() == 0:
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")

    info = machine_info(pyrobed, lmp)
    err("== machine ==")
    for k, v in info.items():
        err(f"  {k}: {v}")
    err(f"  invocation: {shlex.join([sys.argv[0]] + sys.argv[1:])}")
    err(f"  out dir: {out}")
    if not lmp:
        err("  LAMMPS: " + ("disabled (--no-lammps)" if args.no_lammps else
                            "lmp not on PATH; lammps_pps and ratio will be null"))
    (out / "machine.json").write_text(json.dumps(info, indent=2) + "\n")

    commands = []
    results = []
    failed = False

    with tempfile.TemporaryDirectory(prefix="pyrobed-bench-inputs-") as tmp:
        tmp = Path(tmp)
        bed_csv = bed_data = None
        if any(SCENES[s][2] for s in args.scenes):
            bed_csv = gunzip_to(bed, tmp / "settled_bed.csv", commands)
            if lmp and not args.clamp_bed:
                bed_data = tmp / "settled_bed.data"
                settled_bed.lammps_data(str(bed_csv), str(bed_data))
                commands.append(f"bench/data/settled_bed.py lammps-data {shlex.quote(str(bed_csv))} "
                                f"{shlex.quote(str(bed_data))}")
            if args.clamp_bed:
                raw = bed_csv
                bed_csv, bed_data = tmp / "settled_bed_clamped.csv", tmp / "settled_bed_clamped.data"
                moved, worst = write_clamped_bed(raw, bed_csv, bed_data)
                commands.append(f"# --clamp-bed: {bed_csv} and {bed_data} written from {raw}")
                err(f"WARNING: --clamp-bed moved {moved} settled-bed particles by up to "
                    f"{worst * 1e6:.3g} um to clear the walls (both codes); results are reported "
                    "as dense-bed-clamped, not the reference dense-bed scene")
            for c in commands:
                err(f"$ {c}")

        for scene in args.scenes:
            case_name, lmp_input, needs_bed = SCENES[scene]
            case = HERE / case_name
            for ranks in args.ranks:
                label = scene + ("-clamped" if needs_bed and args.clamp_bed else "")
                rdir = out / label / f"np{ranks}"
                rdir.mkdir(parents=True, exist_ok=True)
                err(f"\n== {label}, {ranks} rank(s), {args.steps} steps ==")
                r = {"scene": label, "ranks": ranks, "steps": args.steps, "particles": None,
                     "pyrobed_pps": None, "lammps_pps": None, "ratio": None}

                # pyrobed
                pdir = rdir / "pyrobed"
                if pdir.exists():
                    shutil.rmtree(pdir)
                cmd = mpi_prefix(mpirun, ranks) + [
                    str(pyrobed), "run", str(case), "--out", str(pdir),
                    "--set", f"time.steps={args.steps}"]
                if needs_bed:
                    cmd += ["--set", f"insert[0].file={json.dumps(str(bed_csv))}"]
                rc, wall = run_logged(cmd, None, rdir / "pyrobed.stdout", env, commands)
                summary = None
                if rc == 0:
                    try:
                        summary = json.loads((pdir / "summary.json").read_text())
                    except (OSError, ValueError) as e:
                        err(f"FAILED: pyrobed exited 0 but {pdir / 'summary.json'}: {e}")
                else:
                    err(f"FAILED: pyrobed exited with {rc} after {wall:.1f} s; "
                        f"output ({rdir / 'pyrobed.stdout'}):\n{tail(rdir / 'pyrobed.stdout')}")
                if summary is None:
                    failed = True
                else:
                    r["particles"] = summary.get("particles")
                    r["pyrobed_pps"] = float(summary["pps"])
                    if summary.get("steps_run") != args.steps or summary.get("ranks") != ranks:
                        err(f"WARNING: pyrobed summary says steps={summary.get('steps_run')} "
                            f"ranks={summary.get('ranks')}, asked for {args.steps}, {ranks}")
                        failed = True
                    err(f"pyrobed: loop {summary['loop_seconds']} s, "
                        f"{summary['particles']} particles, {summary.get('rebuilds')} rebuilds, "
                        f"pps {fmt_sci(summary['pps'])} (process wall {wall:.1f} s)")
                    try:
                        table = pyrobed_timing_table((pdir / "log.txt").read_text())
                    except OSError:
                        table = None
                    err(f"-- pyrobed per-task timing ({pdir / 'log.txt'}) --")
                    err(table if table else "(no timing table found in log.txt)")

                # LAMMPS
                if lmp:
                    ldir = rdir / "lammps"
                    ldir.mkdir(exist_ok=True)
                    log = ldir / "log.lammps"
                    if log.exists():
                        log.unlink()
                    cmd = mpi_prefix(mpirun, ranks) + [
                        lmp, "-in", str(LAMMPS_INPUTS / lmp_input), "-var", "steps", str(args.steps),
                        "-log", str(log)]
                    if needs_bed:
                        cmd += ["-var", "data", str(bed_data)]
                    rc, wall = run_logged(cmd, ldir, ldir / "screen.txt", env, commands)
                    text = log.read_text(errors="replace") if log.exists() else ""
                    m = LOOP_RE.search(text)
                    if rc != 0 or not m:
                        failed = True
                        err(f"FAILED: LAMMPS exited with {rc}"
                            + ("" if m else ", no 'Loop time' line") +
                            f"; output ({ldir / 'screen.txt'}):\n{tail(ldir / 'screen.txt')}")
                    else:
                        loop, procs, steps, atoms = (float(m[1]), int(m[2]), int(m[3]),
                                                     int(m[4]))
                        r["lammps_pps"] = atoms * steps / loop
                        err(f"LAMMPS: {m[0]} -> pps {fmt_sci(r['lammps_pps'])} "
                            f"(process wall {wall:.1f} s)")
                        if procs != ranks or steps != args.steps:
                            err(f"WARNING: LAMMPS ran {steps} steps on {procs} procs, "
                                f"asked for {args.steps} on {ranks}")
                            failed = True
                        if r["particles"] is not None and atoms != r["particles"]:
                            err(f"WARNING: particle counts differ: pyrobed {r['particles']}, "
                                f"LAMMPS {atoms}; the ratio compares different scenes")
                            failed = True
                        table = lammps_timing_table(text)
                        if table:
                            err(f"-- LAMMPS timing breakdown ({log}) --")
                            err(table)
                        if r["pyrobed_pps"] is not None:
                            r["ratio"] = r["pyrobed_pps"] / r["lammps_pps"]

                results.append(r)
                line = result_line(r)
                print(line, flush=True)
                with open(out / "results.jsonl", "a") as f:
                    f.write(line + "\n")

    (out / "commands.txt").write_text("\n".join(commands) + "\n")
    err("\n== results ==")
    for r in results:
        err(result_line(r))
    err(f"raw logs, commands.txt, machine.json, results.jsonl in {out}")
    if failed:
        err("one or more runs FAILED or mismatched (see above)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
