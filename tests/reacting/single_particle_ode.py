#!/usr/bin/python3
"""Independent reference for one cellulose particle heated by hot N2 (tests/reacting).

The same equations as the engine (PHYSICS.md §3.4-3.6), solved as one ODE system with scipy's
solve_ivp (Radau, rtol 1e-10) instead of the engine's exact kinetic step and explicit heat step:

  dMc/dt = -k1 Mc,  dMa/dt = k1 Mc - (k2 + k3) Ma,  dMch/dt = Y k3 Ma,  k_j = A_j exp(-E_j/(R T))
  C dT/dt = h A (T_f - T) + q_r,  C = (Mc + Ma) c_p + Mch c_p,char,  q_r = -(ΔH1 k1 Mc + ΔH2 k2 Ma + ΔH3 k3 Ma)
  h A = π Nu k_f d,  Nu = 2 (Gunn at ε_f = 1, Re = 0),  d = d0 (V/V0)^(1/3), Di Blasi pattern 4:
  V/V0 = (Mc + Ma + Mch)/M0 (constant density)

Usage: single_particle_ode.py ENGINE.csv  (columns t, T, cellulose, active, char, mass fractions
of M0). Prints the largest differences; exit status 1 when T differs by more than 1e-3 of
T_f - T0 or the conversion by more than 1e-3 at any row.
"""
import sys

import numpy as np
from scipy.integrate import solve_ivp

R = 8.314
A = (2.8e19, 3.28e14, 1.3e10)
E = (242.4e3, 196.5e3, 150.5e3)
H = (0.0, 255e3, -20e3)
Y = 0.35
T_F, T_0 = 773.0, 300.0
D0, RHO, CP, CP_CHAR, K_F = 4e-4, 600.0, 2300.0, 1100.0, 0.0565
M0 = RHO * np.pi / 6 * D0**3


def rhs(_t, y):
    mc, ma, mch, T = y
    k1, k2, k3 = (a * np.exp(-e / (R * T)) for a, e in zip(A, E))
    x = mc + ma + mch
    d = D0 * np.cbrt(x)
    hA = np.pi * 2.0 * K_F * d
    q_r = -M0 * (H[0] * k1 * mc + H[1] * k2 * ma + H[2] * k3 * ma)
    return [-k1 * mc, k1 * mc - (k2 + k3) * ma, Y * k3 * ma,
            (hA * (T_F - T) + q_r) / (M0 * ((mc + ma) * CP + mch * CP_CHAR))]


def main():
    rows = np.loadtxt(sys.argv[1], delimiter=",", skiprows=1)
    t = rows[:, 0]
    sol = solve_ivp(rhs, (0.0, t[-1]), [1.0, 0.0, 0.0, T_0], method="Radau", t_eval=t,
                    rtol=1e-10, atol=1e-13)
    if not sol.success:
        print("solve_ivp failed:", sol.message)
        return 1
    dT = np.abs(rows[:, 1] - sol.y[3]) / (T_F - T_0)
    conv_engine = 1.0 - rows[:, 2] - rows[:, 3]
    conv_ref = 1.0 - sol.y[0] - sol.y[1]
    dX = np.abs(conv_engine - conv_ref)
    dC = np.abs(rows[:, 4] - sol.y[2])
    half = np.searchsorted(conv_ref, 0.5)
    print(f"{len(t)} rows to t = {t[-1]:g} s: max |dT|/(T_f - T0) = {dT.max():.3e} "
          f"(at t = {t[dT.argmax()]:.4g} s), max |d conversion| = {dX.max():.3e}, "
          f"max |d char| = {dC.max():.3e}; reference: half converted at t = {t[half]:.4g} s "
          f"(T = {sol.y[3][half]:.1f} K), final conversion {conv_ref[-1]:.6f}, "
          f"char {sol.y[2][-1]:.5f}, T {sol.y[3][-1]:.2f} K")
    ok = dT.max() < 1e-3 and dX.max() < 1e-3 and conv_ref[-1] > 0.9999
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
