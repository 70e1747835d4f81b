"""Shared by the verification scripts: run a case (optionally under MPI) and fail loudly."""
import subprocess
import sys


def run_case(pyrobed, case, work, mpiexec=None, ranks=None, extra=()):
    """pyrobed run CASE --out WORK --overwrite [extra], under 'MPIEXEC --oversubscribe -np RANKS' when
    given; exits with the run's output when it fails; returns the CompletedProcess."""
    cmd = [pyrobed, "run", case, "--out", work, "--overwrite", *extra]
    if mpiexec:
        cmd = [mpiexec, "--oversubscribe", "-np", str(ranks)] + cmd
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"run failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
    return r
