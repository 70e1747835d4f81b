#!/usr/bin/python3
"""Minimum fluidization (issue 4): the paper's sand (d = 520 µm, 2649 kg/m³) in a narrow bed of N2
at 773 K, inlet velocity ramped linearly from 0 (docs/verification.md, "Minimum fluidization").

usage: min_fluidization.py PYROBED CASE WORKDIR [MPIEXEC NP]

1. settle: CASE's sibling min_fluidization_settle.toml (DEM only) drops a loose lattice into a
   packed bed; its final positions become WORKDIR/bed.csv;
2. ramp: CASE starts from that bed at rest (insert[0].file = WORKDIR/bed.csv) with the inlet
   velocity U(t) = U0 min(1, t / ramp) and prints the bed pressure drop in its thermo lines
   (bed_dP = mean p of the bottom cell layer - mean p of the top cell layer);
3. checks
   (a) plateau: the mean bed_dP over the fluidized part (U >= 1.3 U_knee) against the weight of
       the suspension between the two cell-centre planes the drop is measured over, i.e. the
       bed weight W/A less the grains below the bottom cell centre (their share, from the
       checkpointed positions, averaged over the plateau), less the gas buoyancy and plus the gas
       head: tolerance 2 %; W/A and the raw ratio are printed too;
   (b) knee: U_knee = plateau / slope, the slope of a line through the origin fitted to the
       packed branch (0.1 U_knee <= U <= 0.7 U_knee), against Ergun's U_mf at the simulated
       eps_mf = 1 - V_solid / (A H), H = 2 <z> the bed height from the mean particle height of
       the last checkpoint before the knee: tolerance 10 %.
Exit 1 on a failed check, 2 on a failed run."""
import glob
import math
import os
import re
import subprocess
import sys
import tomllib

import h5py
import numpy as np

R_GAS = 8314.462618  # J/kmol/K
PLATEAU_TOL = 0.02
KNEE_TOL = 0.10


def run(cmd_prefix, pyrobed, case, out, extra=()):
    cmd = cmd_prefix + [pyrobed, "run", case, "--out", out, "--overwrite"] + list(extra)
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        print(f"run failed ({r.returncode}): {' '.join(cmd)}\n{r.stdout}\n{r.stderr}")
        sys.exit(2)
    return r.stdout


def checkpoints(run_dir):
    """(time, positions, gas p by global cell index, masses, vertical momentum of the grains) of
    every checkpoint, oldest first."""
    out = []
    for fn in sorted(glob.glob(os.path.join(run_dir, "checkpoints", "checkpoint_*.h5"))):
        with h5py.File(fn, "r") as f:
            x = f["particles/position"][()]
            p = None
            if "gas/p" in f:
                p = np.empty(f["gas/p"].shape[0])
                p[f["gas/p_index"][()]] = f["gas/p"][()]
            m = f["particles/mass"][()]
            pz = float(np.sum(m * f["particles/velocity"][()][:, 2]))
            out.append((float(f.attrs["time"]), x, p, m, pz))
    return out


def thermo(stdout):
    """(time, bed_dP) of the thermo lines."""
    t, dp = [], []
    for line in stdout.splitlines():
        f = line.split()
        if len(f) == 10 and re.fullmatch(r"\d+", f[0]):
            t.append(float(f[1]))
            dp.append(float(f[8]))
    return np.array(t), np.array(dp)


def ergun_umf(eps, d, mu, rho_g, rho_p, g):
    """Root of 150 mu U (1-e)^2/(e^3 d^2) + 1.75 rho_g U^2 (1-e)/(e^3 d) = (1-e)(rho_p-rho_g) g."""
    a = 1.75 * rho_g * (1 - eps) / (eps**3 * d)
    b = 150 * mu * (1 - eps) ** 2 / (eps**3 * d**2)
    c = (1 - eps) * (rho_p - rho_g) * g
    return 2 * c / (b + math.sqrt(b * b + 4 * a * c))


def cap_volume_below(zc, r, z0):
    """Volume of spheres (centres zc, radius r) below the plane z = z0."""
    h = np.clip(z0 - (zc - r), 0.0, 2 * r)  # height of the part below the plane
    return math.pi * h * h * (3 * r - h) / 3


def analyse(run_dir, stdout):
    with open(os.path.join(run_dir, "case.toml"), "rb") as fh:
        case = tomllib.load(fh)
    gas, dom = case["gas"], case["domain"]
    lo, hi = np.array(dom["lo_m"]), np.array(dom["hi_m"])
    g = -dom["gravity_m_s2"][2]
    rho_p = case["materials"][0]["density_kg_m3"]
    d = case["insert"][0]["diameter_m"]
    r = d / 2
    mu = gas["viscosity_pa_s"]
    rho_g = gas["pressure_pa"] * gas["molar_mass_kg_kmol"] / (R_GAS * gas["temperature_k"])
    u0, ramp = gas["z_lo_velocity_m_s"], gas["z_lo_velocity_ramp_s"]
    nz = gas["cells"][2]
    dz = (hi[2] - lo[2]) / nz
    area = (hi[0] - lo[0]) * (hi[1] - lo[1])

    t, dp = thermo(stdout)
    u = u0 * np.minimum(1.0, t / ramp)
    ck = checkpoints(run_dir)
    n = ck[0][1].shape[0]
    mass = float(np.sum(ck[0][3]))
    v_solid = mass / rho_p
    w_over_a = mass * g / area

    # packed branch and plateau, iterated from a first guess (slope of the first quarter of the
    # ramp, certainly packed for U_mf > U0/4)
    early = (u > 0) & (t <= 0.25 * ramp)
    slope = np.sum(dp[early] * u[early]) / np.sum(u[early] ** 2)
    u_knee = w_over_a / slope
    for _ in range(5):
        packed = (u >= 0.1 * u_knee) & (u <= 0.7 * u_knee)
        fluid = u >= 1.3 * u_knee
        slope = np.sum(dp[packed] * u[packed]) / np.sum(u[packed] ** 2)
        plateau = float(np.mean(dp[fluid]))
        u_knee = plateau / slope
    packed = (u >= 0.1 * u_knee) & (u <= 0.7 * u_knee)
    fluid = u >= 1.3 * u_knee
    if packed.sum() < 20 or fluid.sum() < 50:
        print(f"too few samples: {packed.sum()} packed, {fluid.sum()} fluidized")
        sys.exit(1)
    # statistical error of the plateau mean: 10 blocks
    blocks = np.array_split(dp[fluid], 10)
    sem = float(np.std([b.mean() for b in blocks], ddof=1) / math.sqrt(len(blocks)))
    fit_rms = float(np.sqrt(np.mean((dp[packed] - slope * u[packed]) ** 2)))

    # (a) what bed_dP should read: the momentum balance of the suspension between the centres of
    # the bottom and top cell layers (z1 = dz/2, z2 = Lz - dz/2) over the window [ta, tb] between
    # the first checkpoint of the fluidized part and the last one: the grains between the planes
    # less their buoyancy, plus the gas head, plus the rate of change of the grains' momentum
    # (a slugging bed rises and falls: several Pa over a few tenths of a second)
    win = [c for c in ck if c[0] >= t[fluid][0] - 1e-12]
    if len(win) < 3:
        print(f"{len(win)} checkpoints in the fluidized part: need 3")
        sys.exit(1)
    ta, tb = win[0][0], win[-1][0]
    z1, z2 = lo[2] + 0.5 * dz, hi[2] - 0.5 * dz
    f_below = float(np.mean([np.sum(cap_volume_below(x[:, 2], r, z1)) / v_solid for (_, x, _, _, _) in win]))
    f_above = float(np.mean([np.sum(cap_volume_below(-x[:, 2], r, -z2)) / v_solid for (_, x, _, _, _) in win]))
    static = w_over_a * (1 - f_below - f_above) * (1 - rho_g / rho_p) + rho_g * g * (z2 - z1)
    inertia = (win[-1][4] - win[0][4]) / ((tb - ta) * area)
    expected = static + inertia
    sel = (t >= ta - 1e-12) & (t <= tb + 1e-12)
    measured = float(np.trapz(dp[sel], t[sel]) / (tb - ta))
    err_a = (measured - expected) / expected
    err_static = (measured - static) / static
    # the same, referred to the inlet face: extrapolate p of the bottom two layers to z = 0
    ratio_inlet = []
    for tc, _, p, _, _ in win:
        if p is not None:
            pz = p.reshape(nz, -1).mean(axis=1)
            ratio_inlet.append((1.5 * pz[0] - 0.5 * pz[1] - pz[-1]) / (pz[0] - pz[-1]))
    inlet_plateau = plateau * float(np.mean(ratio_inlet)) if ratio_inlet else float("nan")

    # (b) eps_mf from the bed height of the last checkpoint before the knee
    t_knee = u_knee / u0 * ramp
    before = [c for c in ck if c[0] <= t_knee]
    t_bed, x_bed = before[-1][0], before[-1][1]
    height = 2 * float(np.mean(x_bed[:, 2] - lo[2]))
    top = float(np.max(x_bed[:, 2]) + r - lo[2])
    eps_mf = 1 - v_solid / (area * height)
    umf = ergun_umf(eps_mf, d, mu, rho_g, rho_p, g)
    err_b = (u_knee - umf) / umf
    # Ergun's packed-bed slope over the measured span (z1 .. H) at eps_mf, viscous + inertial at U
    ergun_slope = (150 * mu * (1 - eps_mf) ** 2 / (eps_mf**3 * d**2)) * (height - z1)

    print(f"bed: {n} grains, W/A = {w_over_a:.4g} Pa, rho_g = {rho_g:.5g} kg/m3, dz = {dz * 1e3:g} mm, "
          f"ramp 0 -> {u0:g} m/s over {ramp:g} s, {len(t)} thermo samples")
    print(f"packed branch: {packed.sum()} samples, slope {slope:.5g} Pa s/m (rms misfit {fit_rms:.3g} Pa); "
          f"Ergun viscous slope at eps_mf over z1..H {ergun_slope:.5g} Pa s/m")
    print(f"plateau: {fluid.sum()} samples (U >= {1.3 * u_knee:.4g} m/s, t >= {t[fluid][0]:.4g} s), mean bed_dP "
          f"{plateau:.5g} Pa +- {sem:.2g} (standard error), min {dp[fluid].min():.4g}, max {dp[fluid].max():.4g}")
    print(f"  window t = {ta:.4g} .. {tb:.4g} s ({len(win)} checkpoints): mean bed_dP {measured:.5g} Pa; grains below "
          f"the bottom cell centre {f_below:.4f}, above the top one {f_above:.4f} of the solid volume")
    print(f"  weight between the cell centres {static:.5g} Pa (error {err_static:+.3%} without inertia), grain momentum "
          f"change {inertia:+.3g} Pa: expected {expected:.5g} Pa, error {err_a:+.3%} (limit {PLATEAU_TOL:.0%})")
    print(f"  raw plateau / (W/A) = {plateau / w_over_a:.4f}; extrapolated to the inlet face {inlet_plateau:.5g} Pa "
          f"= {inlet_plateau / w_over_a:.4f} W/A")
    print(f"knee: U_knee = {u_knee:.5g} m/s (t = {t_knee:.4g} s); bed at t = {t_bed:.4g} s: H = 2<z> = {height * 1e3:.4g} mm "
          f"(top grain {top * 1e3:.4g} mm), eps_mf = {eps_mf:.4f}")
    print(f"  Ergun U_mf at eps_mf = {umf:.5g} m/s: error {err_b:+.3%} (limit {KNEE_TOL:.0%}); "
          f"Ergun U_mf changes by {100 * (ergun_umf(eps_mf + 0.005, d, mu, rho_g, rho_p, g) / ergun_umf(eps_mf - 0.005, d, mu, rho_g, rho_p, g) - 1):.1f} % per 0.01 of eps")
    ok = abs(err_a) < PLATEAU_TOL and abs(err_b) < KNEE_TOL
    print("PASS" if ok else "FAIL")
    return ok


def main():
    pyrobed, case, work = sys.argv[1:4]
    prefix = [sys.argv[4], "--oversubscribe", "-np", sys.argv[5]] if len(sys.argv) > 5 else []
    os.makedirs(work, exist_ok=True)
    settle_case = os.path.join(os.path.dirname(os.path.abspath(case)), "min_fluidization_settle.toml")
    settle_dir = os.path.join(work, "settle")
    run(prefix, pyrobed, settle_case, settle_dir)
    with h5py.File(sorted(glob.glob(settle_dir + "/checkpoints/checkpoint_*.h5"))[-1], "r") as f:
        x = f["particles/position"][()][np.argsort(f["particles/id"][()])]
        ke = 0.5 * float(np.sum(f["particles/mass"][()] * np.sum(f["particles/velocity"][()] ** 2, axis=1)))
    bed = os.path.join(work, "bed.csv")
    np.savetxt(bed, x, fmt="%.12e", delimiter=",", header="x,y,z (m): settled bed of min_fluidization_settle.toml")
    print(f"settled bed: {x.shape[0]} grains, kinetic energy {ke:.3g} J -> {bed}")
    ramp_dir = os.path.join(work, "ramp")
    stdout = run(prefix, pyrobed, case, ramp_dir, ["--set", f"insert[0].file={bed}"])
    sys.exit(0 if analyse(ramp_dir, stdout) else 1)


if __name__ == "__main__":
    main()
