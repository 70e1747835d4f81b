#!/usr/bin/python3
"""Runs a command and passes when its exit code is the expected one AND its output matches.

usage: expect_cli.py EXIT REGEX COMMAND [ARG...]

EXIT: the expected exit code (docs/exit-codes.md: 0 finished, 2 input error, 3 numerical
failure, ...). REGEX: a Python regular expression searched in stdout + stderr, '.' matching
newlines. ctest's PASS_REGULAR_EXPRESSION ignores the exit code and WILL_FAIL accepts any
non-zero one (a crash too); this asserts both, and says which failed.
"""
import re
import subprocess
import sys

if len(sys.argv) < 4:
    sys.exit(__doc__)
want = int(sys.argv[1])
pattern = sys.argv[2]
r = subprocess.run(sys.argv[3:], capture_output=True, text=True)
out = r.stdout + r.stderr
print(out)
problems = []
if r.returncode != want:
    problems.append(f"exit code {r.returncode}, expected {want}")
if re.search(pattern, out, re.S) is None:
    problems.append(f"the output does not match {pattern!r}")
if problems:
    print("expect_cli: FAILED: " + "; ".join(problems))
    sys.exit(1)
print(f"expect_cli: ok (exit code {want}, output matches)")
