#!/usr/bin/python3
"""Independent quadrature reference for pyrobed::thermal::pfp_conductance.

Writes a table of rows  r_i r_j l s_min lens_factor G  (SI; G in W/K for k_f = 1 W/m/K) with
    G = ∫_{R_in}^{R_out} 2π r dr / max(l - sqrt(r_i² - r²) - sqrt(r_j² - r²), s_min)
integrated in r by scipy.integrate.quad (QUADPACK), the kink where the gap equals s_min given
as a break point. R_in = 0 apart, the contact circle when touching; R_out = the circle where
the gas lens (radius lens_factor · max(r_i, r_j)) meets the smaller sphere; G = 0 beyond the
lens edge. The circles come from the two-sphere intersection radius in its factored (Heron)
form, so that the reference keeps its accuracy next to the lens edge where R_out -> 0.

Usage: pfp_reference.py OUT.txt   (run by ctest before thermal_pfp_quadrature)
"""
import math
import sys

from scipy.integrate import quad


def circle_radius_sq(a, b, l):
    """Squared radius of the circle where spheres of radii a, b with centres l apart meet."""
    return (a + b - l) * (a + b + l) * (l - abs(a - b)) * (l + abs(a - b)) / (4.0 * l * l)


def pfp_quadrature(r_i, r_j, l, s_min, lens):
    rk, rl = max(r_i, r_j), min(r_i, r_j)
    r_lens = lens * rk
    if l >= r_lens + rl:
        return 0.0, 0.0
    r_out = math.sqrt(circle_radius_sq(r_lens, rl, l))
    r_in = math.sqrt(circle_radius_sq(rk, rl, l)) if l < rk + rl else 0.0

    def integrand(r):
        gap = l - math.sqrt(rk * rk - r * r) - math.sqrt(rl * rl - r * r)
        return 2.0 * math.pi * r / max(gap, s_min)

    # the radius where the gap equals s_min: the intersection circle at distance l - s_min
    points = []
    a_star = l - s_min
    if a_star > rk - rl:
        u_star = circle_radius_sq(rk, rl, a_star)
        if u_star > 0.0 and r_in < math.sqrt(u_star) < r_out:
            points = [math.sqrt(u_star)]
    value, error = quad(integrand, r_in, r_out, points=points or None, epsabs=0.0,
                        epsrel=1e-13, limit=400)
    return value, error


def rows():
    um = 1e-6
    lens = 1.04
    pairs = [
        (260 * um, 260 * um),                # sand-sand, equal
        (260 * um, 200 * um),                # sand-cellulose
        (200 * um, 260 * um),                # the same pair in the other order
        (260 * um, 260 * um * (1 + 1e-9)),   # nearly equal
        (260 * um * (1 - 1e-9), 260 * um),   # nearly equal, the other side
        (260 * um, 57 * um),                 # sand and a pattern-4 char particle
    ]
    for r_i, r_j in pairs:
        rk, rl = max(r_i, r_j), min(r_i, r_j)
        edge = lens * rk + rl - (rk + rl)  # gap at the lens edge
        for s_min in (1e-6, 1e-7):
            gaps = [-0.02 * rl, -5e-6, -1e-6, -1e-7, -1e-9, 0.0, 1e-9, 0.5 * s_min, s_min,
                    2 * s_min, 3e-6, 1e-5 * rk / (260 * um), 0.25 * edge, 0.5 * edge,
                    0.9 * edge, 0.99 * edge, edge * (1 - 1e-6), edge * (1 - 1e-9),
                    edge * 1.01]
            for gap in gaps:
                l = rk + rl + gap
                g, err = pfp_quadrature(r_i, r_j, l, s_min, lens)
                # the quadrature's own error must be far below the 1e-6 test tolerance
                assert err <= 1e-11 * abs(g) + 1e-300, (r_i, r_j, l, s_min, g, err)
                yield r_i, r_j, l, s_min, lens, g


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: pfp_reference.py OUT.txt")
    table = list(rows())
    with open(sys.argv[1], "w") as out:
        out.write("# r_i_m r_j_m l_m s_min_m lens_factor G_W_per_K_at_k_f_1 (pfp_reference.py)\n")
        for row in table:
            out.write(" ".join(repr(float(v)) for v in row) + "\n")
    print(f"{len(table)} rows -> {sys.argv[1]}")


if __name__ == "__main__":
    main()
