#!/usr/bin/python3
"""Frozen packed bed at 773 K cooled by N2 entering at 300 K (issue 12): the outlet gas
temperature and the bed's mean temperature against an independent 1-D two-phase energy balance,
within 2 % of the temperature difference at every checkpoint (every 2 ms over 40 ms).

usage: packed_bed_thermal.py PYROBED CASE WORKDIR [MPIEXEC NP]

The reference (written here, not pyrobed's code): plug flow through the bed's own layers (the
lateral means of ε_f of the run's first checkpoint, one value per gas cell layer; the grains are
frozen), low Mach (ρ = p M / (R T)), gas and solid energy with Gunn's exchange:
    ε ρ c_p ∂T_f/∂t + G c_p ∂T_f/∂z = h a (T_s − T_f),   ∂G/∂z = −ε ∂ρ/∂t = ε ρ/T_f ∂T_f/∂t
    (1 − ε) ρ_s c_s ∂T_s/∂t = h a (T_f − T_s),            a = 6 (1 − ε)/d,  h = Nu k_f / d,
    Nu = Gunn(ε, Re = d G / μ, Pr),
integrated with scipy's LSODA on 10 and 20 cells per gas layer (first-order upwind) and
extrapolated (Richardson: 2 R(20) − R(10)); against 40 cells per layer the 20-cell solution is
0.4 % of ΔT off and the extrapolation 0.1 %. Gas conduction is left out: its Péclet number G c_p L / (ε k_f) is
~4e5. Why 2 %: the cold front through the bed is sharp (the gas holds most of the heat
capacity), and the run resolves it with 32 gas layers of van Leer convection. Measured with this
case, its layers and scheme varied (largest outlet difference / ΔT): first-order upwind on 12
layers ~20 %, van Leer on 12 layers ~4 %, on 24 2.05 %, on 32 1.57 % (bed mean 0.4 %): the
difference is the grid's smearing of the front and shrinks about linearly with the layer
height (the limiter is first order at the front's edges); 2 % bounds the 32-layer run. A wrong
exchange area, Nu, heat capacity or deposit shifts the histories by 5-40 %.
"""
import glob
import math
import sys

import h5py
import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from verify_run import run_case  # noqa: E402
import tomllib  # noqa: E402

R = 8314.462618
TOL = 0.02

pyrobed, case, work = sys.argv[1:4]
run_case(pyrobed, case, work, *sys.argv[4:6])
cfg = tomllib.load(open(case, "rb"))
gas, mat = cfg["gas"], cfg["materials"][0]
d = cfg["insert"][0]["diameter_m"]
mu, cp, kf, M, p = (gas["viscosity_pa_s"], gas["heat_capacity_j_kg_k"], gas["conductivity_w_m_k"],
                    gas["molar_mass_kg_kmol"], gas["pressure_pa"])
rho_cs = mat["density_kg_m3"] * mat["heat_capacity_j_kg_k"]
T0, Tin, U = cfg["insert"][0]["temperature_k"], gas["z_lo_temperature_k"], gas["z_lo_velocity_m_s"]
nx, ny, nz = gas["cells"]
L = cfg["domain"]["hi_m"][2] - cfg["domain"]["lo_m"][2]

files = sorted(glob.glob(work + "/checkpoints/checkpoint_*.h5"))
assert len(files) >= 15, files


def layers(f, name):
    v, idx = f["gas/" + name][()], f["gas/" + name + "_index"][()]
    k = idx // (nx * ny)
    return np.array([v[k == j].mean() for j in range(nz)])


times, t_out, t_bed = [], [], []
with h5py.File(files[0]) as f:
    eps_layers = layers(f, "eps_f")
for name in files:
    with h5py.File(name) as f:
        times.append(float(f.attrs["time"]))
        t_out.append(layers(f, "temperature")[-1])
        t_bed.append(float(f["particles/temperature"][()].mean()))
times, t_out, t_bed = map(np.array, (times, t_out, t_bed))

def reference(per):
    """The 1-D model on `per` cells per gas layer: (outlet gas, bed mean) at the checkpoint times."""
    n = nz * per
    dz = L / n
    eps = np.repeat(eps_layers, per)
    a = 6 * (1 - eps) / d

    def rhs(_, y):
        tf, ts = y[:n], y[n:]
        dtf, dts = np.empty(n), np.empty(n)
        g, up = G_in, Tin
        for i in range(n):  # march the mass flux with the gas temperature's change
            rho = p * M / (R * tf[i])
            h = gunn(eps[i], d * g / mu) * kf / d
            s = h * a[i] * (ts[i] - tf[i])
            dtf[i] = (s - g * cp * (tf[i] - up) / dz) / (eps[i] * rho * cp)
            dts[i] = -s / ((1 - eps[i]) * rho_cs)
            g += dz * eps[i] * rho / tf[i] * dtf[i]
            up = tf[i]
        return np.concatenate([dtf, dts])

    sol = solve_ivp(rhs, (0, times[-1]), np.full(2 * n, T0), method="LSODA", t_eval=times,
                    rtol=1e-7, atol=1e-4)
    assert sol.success, sol.message
    w = 1 - eps
    return sol.y[n - 1], (sol.y[n:] * w[:, None]).sum(axis=0) / w.sum()


pr = cp * mu / kf
G_in = p * M / (R * Tin) * U


def gunn(e, re):
    return (7 - 10 * e + 5 * e * e) * (1 + 0.7 * re**0.2 * pr ** (1 / 3)) + \
        (1.33 - 2.4 * e + 1.2 * e * e) * re**0.7 * pr ** (1 / 3)


# first-order upwind converges as 1/cells: Richardson's 2 R(2h) - R(h) removes that term
(o10, b10), (o20, b20) = reference(10), reference(20)
ref_out, ref_bed = 2 * o20 - o10, 2 * b20 - b10
dT = T0 - Tin
e_out = np.abs(t_out - ref_out) / dT
e_bed = np.abs(t_bed - ref_bed) / dT
print(f"bed layers: eps_f {eps_layers.min():.3f} .. {eps_layers.max():.3f}, NTU "
      f"{gunn(eps_layers.mean(), d * G_in / mu) * kf / d * 6 * (1 - eps_layers.mean()) / d * L / (G_in * cp):.2f}")
print("   t (ms)   T_out run    ref      T_bed run    ref    (K)")
for k in range(len(times)):
    print(f"  {1e3 * times[k]:6.1f}   {t_out[k]:8.2f} {ref_out[k]:8.2f}   {t_bed[k]:8.2f} {ref_bed[k]:8.2f}")
print(f"largest differences / ΔT: outlet gas {e_out.max():.4f}, bed {e_bed.max():.4f} (bound {TOL}); "
      f"the reference's own: {np.abs(o20 - o10).max() / dT:.4f} between 10 and 20 cells per "
      "layer, its extrapolation an order better")
# the histories must have moved (a bed that never cooled would pass trivially)
assert ref_bed[-1] < T0 - 0.3 * dT and ref_out[-1] < T0 - 0.3 * dT, "the bed barely cooled"
sys.exit(0 if e_out.max() <= TOL and e_bed.max() <= TOL else 1)
