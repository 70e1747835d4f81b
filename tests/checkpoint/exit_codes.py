#!/usr/bin/python3
"""The exit codes of damaged checkpoints and of a failed final checkpoint (docs/exit-codes.md).

1. `pyrobed run CASE --set time.steps=S` writes its final checkpoint C at step S (exit 0), and
   `pyrobed inspect C` exits 0.
2. The file is damaged, one code whichever check finds it: copies of C truncated (to half, to
   all but its last byte) fail when opened, a copy with one flipped byte in the middle of the
   first chunk of particles/position fails its Fletcher32 checksum: `pyrobed inspect` exits 2
   with "damaged checkpoint: <file>" on stderr for each (also under mpirun -np 2 for the flip,
   where the ranks verify the chunks together). As a user other than root, an unreadable file
   exits 6.
3. The final checkpoint fails to write (disk full): `pyrobed resume RUN --set time.steps=2S`
   under RLIMIT_FSIZE = half of C's size (SIGXFSZ ignored, so write() returns EFBIG: the disk
   full of tests/checkpoint/test_failed_write.cpp) exits 6; stderr and log.txt name the newest
   checkpoint that exists, C (step S); C still verifies; no checkpoint of step 2S, no .tmp.
4. The same with a periodic checkpoint at step 1.5 S that fails first (logged, the run goes on):
   still exit 6 and the newest checkpoint named (not HDF5's segmentation fault at exit over the
   file of a failed write, which the space probe before every checkpoint prevents).

The file size limit applies to the rank only (mpiexec -np 1 runs this script as a wrapper that
sets it, ignores SIGXFSZ and execs pyrobed): Open MPI's own shared-memory files (PMIx, in the
launcher) must not hit it.

usage: exit_codes.py PYROBED MPIEXEC WORKDIR CASE [STEPS=200]
       exit_codes.py --exec-limited BYTES COMMAND... (the wrapper)
"""
import os
import resource
import shutil
import signal
import subprocess
import sys

if sys.argv[1] == "--exec-limited":
    limit_bytes = int(sys.argv[2])
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # inherited through exec: write() gets EFBIG
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))
    os.execv(sys.argv[3], sys.argv[3:])

import h5py  # noqa: E402

pyrobed, mpiexec, workdir, case = sys.argv[1:5]
steps = int(sys.argv[5]) if len(sys.argv) > 5 else 200

env = dict(os.environ)
if os.geteuid() == 0:
    env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
env.setdefault("OMPI_MCA_rmaps_base_oversubscribe", "1")
env.setdefault("OMPI_MCA_mpi_yield_when_idle", "1")

failures = []
checked = 0


def expect(ok, what):
    global checked
    checked += 1
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)


def run(args, limit_bytes=None, ranks=None, timeout=120):
    """Runs pyrobed (directly, or under mpiexec -np RANKS; with a file size limit on the rank:
    under mpiexec -np 1 through the wrapper); returns (exit code, stdout, stderr)."""
    if limit_bytes:
        ranks = 1
        wrapper = [sys.executable, os.path.abspath(__file__), "--exec-limited", str(limit_bytes)]
    else:
        wrapper = []
    cmd = ([mpiexec, "--oversubscribe", "-np", str(ranks)] if ranks else []) + wrapper + \
        [pyrobed] + args
    print("$ " + " ".join(cmd), flush=True)
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def tail(text, n=15):
    return "\n".join("    " + l for l in text.splitlines()[-n:])


shutil.rmtree(workdir, ignore_errors=True)
os.makedirs(workdir)
run_dir = os.path.join(workdir, "run")
ckpt_dir = os.path.join(run_dir, "checkpoints")

# 1. a run and its final checkpoint
rc, out, err = run(["run", case, "--out", run_dir, "--overwrite", "--set", f"time.steps={steps}",
                    "--set", "checkpoint.every_steps=0", "--set", "output.vtk_every=0"])
good = os.path.join(ckpt_dir, f"checkpoint_{steps:012d}.h5")
if rc != 0 or not os.path.isfile(good):
    print(out + err)
    sys.exit(f"FAIL: the run exited {rc}, final checkpoint {good} "
             f"{'exists' if os.path.isfile(good) else 'missing'}")
size = os.path.getsize(good)
rc, out, err = run(["inspect", good])
expect(rc == 0 and "checksums       OK" in out, f"inspect of the intact checkpoint: exit {rc} (0)")

# 2. damaged copies: one exit code, one message
damaged = os.path.join(workdir, "damaged")
os.makedirs(damaged)
cases = []
for name, keep in [("truncated_half.h5", size // 2), ("truncated_last_byte.h5", size - 1)]:
    path = os.path.join(damaged, name)
    shutil.copyfile(good, path)
    os.truncate(path, keep)
    cases.append((path, f"truncated to {keep} of {size} bytes"))
flipped = os.path.join(damaged, "flipped.h5")
shutil.copyfile(good, flipped)
with h5py.File(flipped, "r") as f:
    d = f["particles/position"]
    info = d.id.get_chunk_info(0)
    offset = info.byte_offset + info.size // 2
with open(flipped, "r+b") as f:
    f.seek(offset)
    b = f.read(1)
    f.seek(offset)
    f.write(bytes([b[0] ^ 0x10]))
cases.append((flipped, f"one byte flipped at offset {offset} (particles/position, chunk 0)"))
for path, what in cases:
    for ranks in ([None, 2] if path == flipped else [None]):
        rc, out, err = run(["inspect", path], ranks=ranks)
        where = f" under mpiexec -np {ranks}" if ranks else ""
        ok = rc == 2 and f"damaged checkpoint: {path}" in err
        expect(ok, f"inspect{where} of a checkpoint {what}: exit {rc} (2), "
                   f"'damaged checkpoint: {os.path.basename(path)}' on stderr: "
                   f"{'yes' if f'damaged checkpoint: {path}' in err else 'no'}")
        if not ok:
            print(tail(out + err))
if os.geteuid() != 0:  # root reads any file
    unreadable = os.path.join(damaged, "unreadable.h5")
    shutil.copyfile(good, unreadable)
    os.chmod(unreadable, 0)
    rc, out, err = run(["inspect", unreadable])
    expect(rc == 6 and "cannot be opened for reading" in err,
           f"inspect of an unreadable checkpoint: exit {rc} (6)")
else:
    print("(as root every file is readable: the unreadable-file case (exit 6) is not run)")

# 3. the final checkpoint of an extended run fails to write: exit 6, the newest one named
limit = size // 2
rc, out, err = run(["resume", run_dir, "--set", f"time.steps={2 * steps}"], limit_bytes=limit)
newest_line = (f"the final checkpoint (step {2 * steps}) was not written; the newest checkpoint: "
               f"{good} (step {steps})")
expect(rc == 6, f"resume whose final checkpoint hits the file size limit: exit {rc} (6)")
expect(newest_line in err, "stderr names the newest checkpoint: " + newest_line)
if rc != 6 or newest_line not in err:
    print(tail(out + err, 30))
with open(os.path.join(run_dir, "log.txt")) as f:
    log = f.read()
expect(newest_line in log, "log.txt names the newest checkpoint")
left = sorted(os.listdir(ckpt_dir))
expect(left == [os.path.basename(good)], f"checkpoints/ holds only the older checkpoint: {left}")
rc, out, err = run(["inspect", good])
expect(rc == 0, f"the older checkpoint still verifies: exit {rc} (0)")

# 4. the same after a failed periodic checkpoint (the run continues past it): still 6, never
#    HDF5's crash at exit over the file of the failed write (every checkpoint probes its space)
run2 = os.path.join(workdir, "run_periodic")
shutil.copytree(run_dir, run2)
log2_start = os.path.getsize(os.path.join(run2, "log.txt"))  # the copy's earlier lines
periodic = steps + steps // 2
rc, out, err = run(["resume", run2, "--set", f"time.steps={2 * steps}",
                    "--set", f"checkpoint.every_steps={periodic}"], limit_bytes=limit)
with open(os.path.join(run2, "log.txt"), "rb") as f:
    log2 = f.read()[log2_start:].decode(errors="replace")
expect(rc == 6, f"resume whose periodic (step {periodic}) and final checkpoints hit the file "
                f"size limit: exit {rc} (6)")
expect(log2.count("checkpoint failed: ") >= 2,
       f"log.txt reports both failed checkpoints: {log2.count('checkpoint failed: ')} (>= 2)")
expect(f"the final checkpoint (step {2 * steps}) was not written" in err,
       "stderr names the newest checkpoint after the failed periodic one")
if rc != 6:
    print(tail(out + err, 30))

expect(checked >= 9, f"{checked} checks ran")
if failures:
    print(f"FAIL: {len(failures)} of {checked} checks")
    sys.exit(1)
print(f"PASS: {checked} checks")
