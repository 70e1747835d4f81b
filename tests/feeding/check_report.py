#!/usr/bin/python3
"""`pyrobed check` describes the feeders (docs/feeding.md, "What check prints").

usage: check_report.py PYROBED CASE.toml MODE [--set key=value ...]
  MODE paper:    the feeder line has the paper's 16.7 g/h and the particles per second
                 ṁ / (ρ π d³ / 6) computed here from the case file (3 significant digits of
                 check's 4), the port occupancy fraction ṅ (d / v) / (A / d²) likewise, no
                 warning, and the removal section names the top outlet
  MODE overfull: the port occupancy line warns (the --set values make it > 0.5), with the
                 fraction computed here
The case's first [[feeders]] table and [[materials]] are read with tomllib; --set overrides of
feeders[0].velocity_m_s are applied to the values computed here too.
"""
import math
import re
import subprocess
import sys
import tomllib


def main():
    pyrobed, case, mode, extra = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
    with open(case, "rb") as f:
        c = tomllib.load(f)
    feeder = c["feeders"][0]
    density = {m["name"]: m["density_kg_m3"] for m in c["materials"]}[feeder["material"]]
    velocity = feeder["velocity_m_s"]
    for a in extra:
        if a.startswith("feeders[0].velocity_m_s="):
            velocity = float(a.split("=", 1)[1])
    d, mdot = feeder["diameter_m"], feeder["mass_flow_kg_s"]
    rate = mdot / (density * math.pi / 6 * d**3)
    lo, hi = feeder["lo_m"], feeder["hi_m"]
    area = (hi[0] - lo[0]) * (hi[1] - lo[1])
    fraction = rate * d / velocity / (area / d**2)
    out = subprocess.run([pyrobed, "check", case] + extra, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"pyrobed check exited {out.returncode}:\n{out.stdout}\n{out.stderr}")
    text = out.stdout
    m = re.search(r"feeder 1 \(.*\): (\w+), d = ([\d.e+-]+) mm, mass flow ([\d.e+-]+) kg/s = "
                  r"([\d.e+-]+) g/h, ([\d.e+-]+) particles/s", text)
    if not m:
        sys.exit("no feeder line in:\n" + text)
    occ = re.search(r"port occupancy: .*\(area/d\^2\): ([\d.e+-]+) (.*)", text)
    if not occ:
        sys.exit("no port occupancy line in:\n" + text)

    def close(a, b, digits):
        return abs(a - b) <= 0.5 * 10 ** (1 - digits) * abs(b)

    errors = []
    if m.group(1) != feeder["material"]:
        errors.append(f"material {m.group(1)}")
    if not close(float(m.group(5)), rate, 4):
        errors.append(f"particles/s {m.group(5)}, expected {rate:.6g}")
    if not close(float(occ.group(1)), fraction, 3):
        errors.append(f"occupancy fraction {occ.group(1)}, expected {fraction:.6g}")
    if mode == "paper":
        if m.group(4) != "16.7":
            errors.append(f"{m.group(4)} g/h, expected the paper's 16.7")
        if "WARNING" in occ.group(2) or fraction > 0.5:
            errors.append("a warning for the paper's port")
        if not re.search(r"removal \(docs/feeding.md\)\n  outlets: z_hi", text):
            errors.append("no removal section with the z_hi outlet")
    elif mode == "overfull":
        if not (fraction > 0.5 and occ.group(2).startswith("WARNING")):
            errors.append(f"no warning at fraction {fraction:.3g}: {occ.group(0)}")
    else:
        errors.append("unknown mode " + mode)
    if errors:
        sys.exit("; ".join(errors) + "\n" + text)
    print(f"feeder: {rate:.6g} particles/s, occupancy fraction {fraction:.4g}: as printed")


if __name__ == "__main__":
    main()
