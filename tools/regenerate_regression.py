#!/usr/bin/python3
"""Regenerate the regression references tests/data/regression/*.csv (docs/verification.md,
"Regression references"): runs every case of tests/regression/regression.py at 1 rank with the
given pyrobed binary and stores its numbers. Use it only after a change that is meant to change
results (a model, a coefficient, a default), and say in the commit message why they changed.

usage: tools/regenerate_regression.py [PYROBED] [NAME...]
  PYROBED defaults to build/app/pyrobed; NAME... to every case.
"""
import os
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
script = os.path.join(root, "tests", "regression", "regression.py")
sys.path.insert(0, os.path.dirname(script))
import regression  # noqa: E402

args = sys.argv[1:]
pyrobed = os.path.join(root, "build", "app", "pyrobed")
if args and os.path.isfile(args[0]):
    pyrobed = os.path.abspath(args.pop(0))
names = args or list(regression.CASES)
work = os.path.join(root, "build", "regression_regenerate")
for name in names:
    if name not in regression.CASES:
        sys.exit(f"unknown regression case '{name}'; known: {', '.join(regression.CASES)}")
    subprocess.run([sys.executable, script, pyrobed, work, name, "--write"], check=True)
