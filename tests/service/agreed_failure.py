#!/usr/bin/python3
"""A numerical failure found on ONE simulation rank ends the whole job cleanly.

Runs `mpiexec -np NP pyrobed run CASE` with the test-only fault injection
PYROBED_FAULT_INJECT="gas_fraction:rank=<last simulation rank>:step=STEP": at the fluid step of
DEM step STEP the particles overfill the first cell of that rank's block, so only that rank's
check in GasPhase::set_gas_fraction fails (engine/base/agreed_failure.hpp). Checks that

  (a) the job ends within TIMEOUT s (a rank-local throw used to hang it in the next halo
      exchange or in the emergency checkpoint's barrier);
  (b) the exit code is 3 (docs/exit-codes.md) and the message of rank 0's log and stderr is the
      failing rank's ("gas volume fraction -0.25... in cell");
  (c) checkpoints/emergency_<STEP>.h5 exists and `pyrobed inspect` verifies it (exit 0) with
      the step STEP.

usage: agreed_failure.py PYROBED MPIEXEC NP ANALYSIS_RANKS WORKDIR CASE [STEP=20] [TIMEOUT=120]
"""
import os
import shutil
import signal
import subprocess
import sys

pyrobed, mpiexec, np, k, workdir, case = sys.argv[1:7]
np, k = int(np), int(k)
step = int(sys.argv[7]) if len(sys.argv) > 7 else 20
timeout = float(sys.argv[8]) if len(sys.argv) > 8 else 120.0
failing = np - k - 1  # the last simulation rank: rank 0 (which prints) must learn its message

env = dict(os.environ)
if os.geteuid() == 0:
    env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
env.setdefault("OMPI_MCA_rmaps_base_oversubscribe", "1")
env.setdefault("OMPI_MCA_mpi_yield_when_idle", "1")
env["PYROBED_FAULT_INJECT"] = f"gas_fraction:rank={failing}:step={step}"

shutil.rmtree(workdir, ignore_errors=True)
os.makedirs(workdir)
run_dir = os.path.join(workdir, "run")
cmd = [mpiexec, "--oversubscribe", "-np", str(np), pyrobed, "run", case, "--overwrite",
       "--out", run_dir, "--set", f"time.steps={step + 200}", "--set", "checkpoint.every_steps=0"]
if k > 0:
    cmd += ["--analysis-ranks", str(k)]
print(" ".join(cmd), f"  (PYROBED_FAULT_INJECT={env['PYROBED_FAULT_INJECT']})", flush=True)
proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                        start_new_session=True)
try:
    out, _ = proc.communicate(timeout=timeout)
except subprocess.TimeoutExpired:
    os.killpg(proc.pid, signal.SIGKILL)
    out, _ = proc.communicate()
    print(out)
    print(f"FAIL: the job did not end within {timeout} s (hang)")
    sys.exit(1)
print(out)

failures = []
if proc.returncode != 3:
    failures.append(f"exit code {proc.returncode}, expected 3 (numerical failure)")
if "numerical failure: gas volume fraction -0.25" not in out:
    failures.append("stderr lacks 'numerical failure: gas volume fraction -0.25' (the failing "
                    "rank's message on rank 0)")
emergency = os.path.join(run_dir, "checkpoints", f"emergency_{step}.h5")
if not os.path.isfile(emergency):
    found = os.listdir(os.path.dirname(emergency)) if os.path.isdir(
        os.path.dirname(emergency)) else []
    failures.append(f"{emergency} missing (checkpoints/: {found})")
else:
    ins = subprocess.run([pyrobed, "inspect", emergency], env=env, capture_output=True, text=True,
                         timeout=60)
    if ins.returncode != 0 or "checksums" not in ins.stdout or "OK" not in ins.stdout:
        failures.append(f"pyrobed inspect {emergency}: exit {ins.returncode}\n{ins.stdout}"
                        f"{ins.stderr}")
    elif not any(line.split()[:2] == ["step", str(step)] for line in ins.stdout.splitlines()):
        failures.append(f"pyrobed inspect {emergency}: no 'step {step}' line\n{ins.stdout}")
for f in failures:
    print("FAIL:", f)
if failures:
    sys.exit(1)
print(f"OK: failure on simulation rank {failing} of {np - k} agreed: exit 3, {emergency} verifies")
