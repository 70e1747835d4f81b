#!/usr/bin/python3
"""`pyrobed check` of the benchmarks' settled bed (bench/data/settled_bed.csv.gz, 84,456 grains of
520 µm pressing into each other and the walls by up to 0.23 % of d) in the cold-flow box: the
start-up particle check passes it (exit 0) and counts every grain.

usage: settled_bed_check.py PYROBED REPO WORK
"""
import gzip
import os
import re
import shutil
import subprocess
import sys

pyrobed, repo, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
bed = os.path.join(work, "settled_bed.csv")
with gzip.open(os.path.join(repo, "bench", "data", "settled_bed.csv.gz"), "rb") as f, \
        open(bed, "wb") as g:
    g.write(f.read())
text = open(os.path.join(repo, "cases", "hu2019", "coldflow.toml")).read()
insert = text[text.index("[[insert]]"):text.index("[neighbor]")]
text = text.replace(insert, f'[[insert]]\nkind = "file"\nmaterial = "sand"\ndiameter_m = 520e-6\n'
                            f'file = "{bed}"\nvelocity = "zero"\n\n')
case = os.path.join(work, "coldflow_settled.toml")
open(case, "w").write(text)
r = subprocess.run([pyrobed, "check", case], capture_output=True, text=True)
print(r.stdout + r.stderr)
want = r"total +84456 .*\n  inside the domain, no coincident pair, no overlap above stability"
if r.returncode != 0 or not re.search(want, r.stdout):
    sys.exit(f"settled_bed_check: FAILED: exit {r.returncode} (expected 0) or no match of {want!r}")
print("settled_bed_check: ok")
