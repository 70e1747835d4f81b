"""budget.csv of a run that was resumed (docs/chemistry.md, "Budget"): the header with units,
one line per thermo line with steps strictly increasing (no line duplicated by the resume), the
expected steps, the mass balance to 1e-10 of the basis and the particles' energy balance to
1e-10 of its terms on every line.

usage: check_budget_csv.py RUN_DIR STEP [STEP ...]   (the steps the file must hold, in order)
"""
import csv
import sys


def main():
    run_dir, expected = sys.argv[1], [int(s) for s in sys.argv[2:]]
    with open(run_dir + "/budget.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    steps = [int(r["step"]) for r in rows]
    if steps != expected:
        sys.exit(f"budget.csv steps {steps}, expected {expected}")
    worst = 0.0
    for r in rows:
        basis = float(r["initial_solid_kg"]) + float(r["fed_kg"])
        residual = abs(float(r["mass_residual_kg"])) / basis
        worst = max(worst, residual)
        if residual > 1e-10:
            sys.exit(f"step {r['step']}: |mass residual| / basis = {residual:.3g} > 1e-10")
        terms = ("particle_enthalpy_j", "initial_particle_enthalpy_j", "fed_enthalpy_j",
                 "exited_enthalpy_j", "reaction_heat_j", "mass_loss_enthalpy_j",
                 "convection_heat_j", "conduction_heat_j")
        scale = sum(abs(float(r[k])) for k in terms)
        energy = abs(float(r["particle_energy_residual_j"]))
        if energy > 1e-10 * scale:
            sys.exit(f"step {r['step']}: |particle energy residual| = {energy:.3g} J of "
                     f"{scale:.3g} J")
        total = sum(float(r[k]) for k in ("yield_char_1", "yield_tar_1", "yield_gas_1",
                                          "unconverted_1"))
        if abs(total - 1.0) > 1e-10:
            sys.exit(f"step {r['step']}: yields + unconverted = {total!r}, expected 1")
    last = rows[-1]
    if not float(last["yield_tar_1"]) > 0:
        sys.exit("no tar yield at the last line: nothing was checked")
    print(f"budget.csv: steps {steps}, worst |mass residual| / basis {worst:.3g}, "
          f"tar yield {float(last['yield_tar_1']):.4g}")


if __name__ == "__main__":
    main()
