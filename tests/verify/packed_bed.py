#!/usr/bin/python3
"""Frozen random packed bed (issue 4): the mean pressure gradient through a randomly packed,
DPVM-deposited bed against Ergun at the bed's mean ε_f, within 1 %.

usage: packed_bed.py PYROBED CASE WORKDIR [MPIEXEC NP]

The gradient is taken between the lateral means of p in the second and the second-to-last cell
layers (the boundary layers hold the particle-free half diameter at the inlet and outlet), and
ε_f is the mean over the cells between those two layer centres (half weight for the two end
layers), i.e. over the same stretch of bed. Why 1 %: Ergun's f(ε) = (1-ε)²/ε³ is convex
(f''/f ≈ 100 at ε = 0.66), so cell-to-cell variations of the random packing (σ_ε ≈ 0.015 on
2 mm cells) would raise a purely series (layered) pressure drop by ½ f''/f σ² ≈ 1 % and lower a
purely parallel one by about as much; in the 3D bed the two nearly cancel (measured -0.04 % at
1-3 ranks). A wrong drag branch, a DPVM volume error, a missing ε_f in the momentum balance or
moving particles (with the sand's own density the slip falls by 0.4 % in 800 steps) shift it by
more than 1 %.
"""
import glob
import math
import sys

import h5py
import numpy as np

from verify_run import run_case  # noqa: E402  (tests/verify/verify_run.py)

pyrobed, case, work = sys.argv[1:4]
run_case(pyrobed, case, work, *sys.argv[4:6])

ckpt = sorted(glob.glob(work + "/checkpoints/checkpoint_*.h5"))[-1]
with h5py.File(ckpt, "r") as f:
    def field(name):
        v = np.empty(f["gas/" + name].shape[0])
        v[f["gas/" + name + "_index"][()]] = f["gas/" + name][()]
        return v
    p, eps = field("p"), field("eps_f")
    d_p = 2 * f["particles/radius"][()].max()
# the case's grid, gas and inlet (kept in the run's resolved case.toml)
import tomllib  # noqa: E402  (Python 3.11, Debian 12)
with open(work + "/case.toml", "rb") as fc:
    c = tomllib.load(fc)
nx, ny, nz = c["gas"]["cells"]
lo, hi = c["domain"]["lo_m"], c["domain"]["hi_m"]
dz = (hi[2] - lo[2]) / nz
mu, U = c["gas"]["viscosity_pa_s"], c["gas"]["z_lo_velocity_m_s"]
rho = c["gas"]["pressure_pa"] * c["gas"]["molar_mass_kg_kmol"] / (8314.462618 *
                                                                    c["gas"]["temperature_k"])
p = p.reshape(nz, ny, nx).mean(axis=(1, 2))
eps_layer = eps.reshape(nz, ny, nx).mean(axis=(1, 2))
k0, k1 = 1, nz - 2
gradient = (p[k0] - p[k1]) / ((k1 - k0) * dz)
w = np.ones(k1 - k0 + 1)
w[0] = w[-1] = 0.5
e = float((eps_layer[k0:k1 + 1] * w).sum() / w.sum())
ergun = 150 * mu * U * (1 - e) ** 2 / (e ** 3 * d_p ** 2) + 1.75 * rho * U ** 2 * (1 - e) / (
    e ** 3 * d_p)
err = gradient / ergun - 1
sigma = float(eps.reshape(nz, ny, nx)[k0:k1 + 1].std())
print(f"random packed bed: mean eps_f {e:.5f} (cell std {sigma:.4f}), -dp/dz {gradient:.3f} Pa/m, "
      f"Ergun {ergun:.3f} Pa/m, relative deviation {err:+.3%}")
sys.exit(0 if abs(err) < 0.01 and math.isfinite(err) else 1)
