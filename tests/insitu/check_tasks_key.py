#!/usr/bin/python3
"""analysis.tasks from the case file: `pyrobed check` and `pyrobed run` with a chosen task list.

Usage: check_tasks_key.py PYROBED DEMO_CASE WORK_DIR

- an unknown name in the file fails with exit code 2 and names file:line:column, the entry, a
  did-you-mean and the allowed names; the same through --set names the override;
- a string instead of an array is a type error naming the expected type;
- `check` prints the resolved list; [] gives the scene's defaults, "default" stands for them and a
  name listed twice is kept once;
- a short run with tasks = ["particle_count", "bed_height"] writes exactly those task groups to
  analysis.h5 (the demo's default set has nine more).
"""
import os
import re
import shutil
import subprocess
import sys

import h5py

pyrobed, demo, work = sys.argv[1:4]
os.makedirs(work, exist_ok=True)
# the demo's settled bed, which its [[insert]] names relative to the case file
shutil.copy(os.path.join(os.path.dirname(demo), "settled_bed.csv"), work)
failures = []


def expect(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def run(args):
    r = subprocess.run([pyrobed] + args, capture_output=True, text=True, timeout=600)
    return r.returncode, r.stdout + r.stderr


def case_with(tasks_line, name):
    """The demo case with `tasks_line` as the first key of its [analysis] table; returns the path
    and the 1-based line of that key."""
    lines = open(demo).read().splitlines()
    at = lines.index("[analysis]") + 1
    lines.insert(at, tasks_line)
    path = os.path.join(work, name)
    open(path, "w").write("\n".join(lines) + "\n")
    return path, at + 1


# an unknown name in the file
path, line = case_with('tasks = ["particle_count", "heigth_profile"]', "typo.toml")
code, out = run(["check", path])
col = len('tasks = ["particle_count", ') + 1
expect(code == 2, f"unknown task: exit code 2 (got {code})")
want = (f'typo.toml:{line}:{col}: analysis.tasks[1] = "heigth_profile": unknown task; '
        "did you mean 'height_profile'?")
expect(want in out, f"unknown task: message '{want}'\n     got: {out.strip()[-400:]}")
expect("allowed: particle_count, height_profile" in out, "unknown task: the allowed names listed")

# the same through --set
code, out = run(["check", demo, "--set", 'analysis.tasks=["exits","particle_cont"]'])
expect(code == 2, f"--set unknown task: exit code 2 (got {code})")
expect(re.search(r'--set analysis.tasks=.*analysis.tasks\[1\] = "particle_cont": unknown task; '
                 r"did you mean 'particle_count'\?", out) is not None,
       f"--set unknown task: message names the override\n     got: {out.strip()[-400:]}")

# wrong type
path, line = case_with('tasks = "particle_count"', "string.toml")
code, out = run(["check", path])
expect(code == 2, f"string instead of array: exit code 2 (got {code})")
expect(f"string.toml:{line}:9: analysis.tasks = \"particle_count\" has the wrong type; "
       "expected an array of strings" in out,
       f"string instead of array: type error\n     got: {out.strip()[-300:]}")


def resolved(out):
    m = re.search(r"^analysis tasks \(analysis\.tasks[^)]*\): (.*)$", out, re.M)
    return m.group(1).split() if m else None


# the defaults, "default" and duplicates
code, out = run(["check", demo])
defaults = resolved(out)
expect(code == 0 and defaults is not None and len(defaults) >= 5,
       f"check prints the default set (got {defaults})")
code, out = run(["check", demo, "--set", 'analysis.tasks=["bed_height","default","exits"]'])
got = resolved(out)
expect(code == 0 and got == ["bed_height"] + [t for t in defaults if t != "bed_height"],
       f"\"default\" expands in place, a name listed twice kept once (got {got})")
code, out = run(["check", demo, "--set", 'analysis.tasks=["particle_count","bed_height"]'])
expect(code == 0 and resolved(out) == ["particle_count", "bed_height"],
       f"an explicit list is run as written (got {resolved(out)})")

# a short run with two tasks: analysis.h5 holds exactly their groups
run_dir = os.path.join(work, "two_tasks")
code, out = run(["run", demo, "--overwrite", "--out", run_dir, "--set", "time.steps=400",
                 "--set", "analysis.window_steps=200", "--set", "output.vtk_every=0",
                 "--set", 'analysis.tasks=["particle_count","bed_height"]'])
expect(code == 0, f"run with two tasks: exit code 0 (got {code})\n{out[-800:]}")
if code == 0:
    with h5py.File(os.path.join(run_dir, "analysis", "analysis.h5"), "r") as f:
        groups = sorted(k for k in f.keys() if isinstance(f[k], h5py.Group))
        print("     analysis.h5 groups:", groups)
        tasks_in_file = [g for g in groups if g in defaults]
        expect(tasks_in_file == ["bed_height", "particle_count"],
               f"analysis.h5 has exactly the two task groups (got {tasks_in_file})")
        steps = list(f["particle_count"]["step"][:])
        expect(steps == [0, 100, 200, 300, 400],
               f"particle_count has a row per sample step 0, 100, .., 400 (got {steps})")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("all checks passed")
