#!/usr/bin/python3
"""Stop requests end a run with a checkpoint and exit code 5; resume finishes it (run service).

1. SIGUSR1 sent to mpirun (which forwards it to every rank) while the run is stepping: the run
   finishes the step, writes a checkpoint, exits 5 and says how to resume.
2. --max-hours: a limit of 2 s stops the run the same way at 0.99 x 2 s.
3. The newest checkpoint is damaged (bit flip in its data): resume skips it, says why, uses the
   previous one and finishes (exit 0).
usage: stop_and_resume.py PYROBED MPIEXEC NP K WORKDIR CASE
"""
import glob
import json
import os
import shutil
import signal
import subprocess
import sys
import time

pyrobed, mpiexec, np_ranks, k_ranks, work, case = sys.argv[1:7]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
fails = []


def cmd(args, ranks=np_ranks):
    return [mpiexec, "--oversubscribe", "-np", str(ranks), pyrobed] + args + \
        ["--analysis-ranks", str(k_ranks)]


long_run = ["--set", "time.steps=100000000", "--set", "output.thermo_every=1000",
            "--set", "output.status_every_s=0.2", "--set", "checkpoint.every_steps=2000"]

# 1. SIGUSR1
run1 = os.path.join(work, "signal")
p = subprocess.Popen(cmd(["run", case, "--out", run1] + long_run), stdout=subprocess.PIPE,
                     stderr=subprocess.STDOUT, text=True)
status = os.path.join(run1, "live", "status.json")
t0 = time.time()
# signal after a periodic checkpoint (every 2000 steps), so that the stop leaves two: part 3
# needs an older one to fall back to (waiting for a step count alone was flaky on a busy machine)
while time.time() - t0 < 120:
    try:
        with open(status) as f:
            if json.load(f)["step"] > 2200 and \
                    glob.glob(os.path.join(run1, "checkpoints", "checkpoint_*.h5")):
                break
    except (OSError, ValueError, KeyError):
        pass
    time.sleep(0.1)
p.send_signal(signal.SIGUSR1)
out, _ = p.communicate(timeout=120)
if p.returncode != 5:
    fails.append(f"SIGUSR1: exit code {p.returncode}, expected 5\n{out}")
# rank 0 names the signal when it has received it itself, else "a signal" (another rank saw it
# first and the stop request came with the step's vote)
if not ("stop requested (SIGUSR1)" in out or "stop requested (a signal)" in out) \
        or "pyrobed resume" not in out:
    fails.append(f"SIGUSR1: log lacks the stop and resume lines\n{out}")
ckpts = sorted(glob.glob(os.path.join(run1, "checkpoints", "checkpoint_*.h5")))
with open(status) as f:
    st = json.load(f)
if not ckpts or st["state"] != "stopped for checkpoint":
    fails.append(f"SIGUSR1: checkpoints {ckpts}, status state {st['state']}")
print(f"SIGUSR1 -> exit {p.returncode}, newest checkpoint {os.path.basename(ckpts[-1])}")

# 2. --max-hours
run2 = os.path.join(work, "maxhours")
t0 = time.time()
r = subprocess.run(cmd(["run", case, "--out", run2, "--max-hours", str(2 / 3600)] + long_run),
                   capture_output=True, text=True, timeout=120)
wall = time.time() - t0
if r.returncode != 5 or "stop requested (--max-hours)" not in r.stdout:
    fails.append(f"--max-hours: exit {r.returncode}\n{r.stdout}\n{r.stderr}")
print(f"--max-hours 2 s -> exit {r.returncode} after {wall:.1f} s of wall time (incl. start-up)")

# 3. damaged newest checkpoint: flip a byte in the middle of the newest file, then finish
ckpts = sorted(glob.glob(os.path.join(run1, "checkpoints", "checkpoint_*.h5")))
if len(ckpts) < 2:
    fails.append(f"need 2 checkpoints to test the fallback, have {ckpts}")
else:
    newest = ckpts[-1]
    size = os.path.getsize(newest)
    with open(newest, "r+b") as f:
        # the particle data fills most of the file; flip bits at 60 % of it
        f.seek(int(size * 0.6))
        b = f.read(1)
        f.seek(int(size * 0.6))
        f.write(bytes([b[0] ^ 0xFF]))
    step_prev = int(os.path.basename(ckpts[-2])[11:23])
    r = subprocess.run(cmd(["resume", run1, "--set", f"time.steps={step_prev + 500}"]),
                       capture_output=True, text=True, timeout=120)
    if r.returncode != 0 or "skipped" not in r.stdout or os.path.basename(ckpts[-2]) not in r.stdout:
        fails.append(f"damaged checkpoint: exit {r.returncode}\n{r.stdout}\n{r.stderr}")
    skipped = [l for l in r.stdout.splitlines() if "skipped" in l]
    print(f"damaged newest -> exit {r.returncode}; {skipped[0] if skipped else 'no skip line'}")

for f in fails:
    print("FAILED:", f)
sys.exit(1 if fails else 0)
