#!/usr/bin/python3
"""RUN/live/status.json of a finished reactive run against the last line of RUN/budget.csv
(docs/monitoring.md, "yields"): the status's yields block is that line's budget, carried in the
status record from simulation rank 0, so every number is equal bit for bit (budget.csv prints
%.17g, the JSON writer the shortest round-trip form); the converted mass is basis x (1 -
unconverted), one multiplication (1e-15 relative). The particle counts per material add up to the
total; a scene with feeders or removal reports its exit count.

usage: check_status_yields.py RUN_DIR [--exits]
"""
import csv
import json
import sys


def main():
    run_dir, exits = sys.argv[1], "--exits" in sys.argv[2:]
    with open(run_dir + "/budget.csv", newline="") as f:
        last = list(csv.DictReader(f))[-1]
    with open(run_dir + "/live/status.json") as f:
        status = json.load(f)
    if status["state"] != "finished":
        sys.exit(f"status.json: state {status['state']!r}, expected 'finished'")
    y = status.get("yields")
    if not y:
        sys.exit("status.json has no yields block")
    if y["step"] != int(last["step"]) or y["step"] != status["step"]:
        sys.exit(f"yields of step {y['step']}, budget.csv's last line {last['step']}, "
                 f"status step {status['step']}")
    pairs = {"time": "time_s", "yield_char": "yield_char_1", "yield_tar": "yield_tar_1",
             "yield_gas": "yield_gas_1", "unconverted": "unconverted_1",
             "initial_solid_kg": "initial_solid_kg", "fed_kg": "fed_kg", "exited_kg": "exited_kg",
             "tar_out_kg": "tar_out_kg", "gas_out_kg": "gas_out_kg"}
    for key, column in pairs.items():
        if y[key] != float(last[column]):
            sys.exit(f"yields.{key} = {y[key]!r}, budget.csv {column} = {last[column]}")
    basis = float(last["initial_solid_kg"]) + float(last["fed_kg"])
    conv = basis * (1.0 - float(last["unconverted_1"]))
    if abs(y["converted_kg"] - conv) > 1e-15 * basis:
        sys.exit(f"yields.converted_kg = {y['converted_kg']!r}, expected {conv!r}")
    if not y["yield_tar"] > 0:
        sys.exit("no tar yield: nothing was checked")
    by = status["particles"]["by_material"]
    if not by or sum(by.values()) != status["particles"]["total"]:
        sys.exit(f"particles by material {by} do not add up to {status['particles']['total']}")
    if exits and status.get("exited_particles") is None:
        sys.exit("status.json has no exited_particles for a scene with removal")
    print(f"status.json: yields of step {y['step']} equal budget.csv's last line "
          f"(tar {y['yield_tar']:.4g}, converted {y['converted_kg']:.4g} kg), particles {by}, "
          f"exited {status.get('exited_particles')}")


if __name__ == "__main__":
    main()
