#!/usr/bin/python3
"""tools/plot_snapshots.py: the bubble count on hand-made maps, and its VTK reader against the
checkpoint of the same step.

usage: test_snapshots.py RUN   (a finished gas run with VTK and a final checkpoint at the same
step, e.g. the CI cold-flow run)
"""
import glob
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import plot_snapshots as ps  # noqa: E402

failed = 0


def check(what, ok):
    global failed
    print(("ok   " if ok else "FAIL ") + what)
    failed += 0 if ok else 1


# 1. Bubble count. A 12 x 8 map (z up, x across): a dense bed (0.45) up to layer 8 with two
#    separate voids (0.95) inside it, one void touching the side wall, and the freeboard (1.0)
#    above: 3 bubbles, 2 + 3 + 2 = 7 cells; the freeboard is not under a dense cell.
e = np.full((12, 8), 1.0)
e[:9, :] = 0.45
e[2:4, 1] = 0.95            # bubble 1: 2 cells
e[5, 3:6] = 0.95            # bubble 2: 3 cells in a row
e[1:3, 7] = 0.95            # bubble 3: at the wall
check("three bubbles under the bed surface", ps.bubbles(e, 0.8, 0.6) == (3, 7))
e[4, 1] = 0.95              # joins bubble 1 to nothing new: still 3 regions, 8 cells
check("a grown bubble stays one region", ps.bubbles(e, 0.8, 0.6) == (3, 8))
e[4, 2] = 0.95
e[5, 2] = 0.95              # bubble 1 now touches bubble 2 (4-neighbour): 2 regions
check("touching bubbles merge", ps.bubbles(e, 0.8, 0.6)[0] == 2)
check("surface layer is the highest dense layer", ps.surface_layer(e, 0.6) == 8)
check("no dense cell: no bubbles", ps.bubbles(np.full((5, 5), 0.9), 0.8, 0.6) == (0, 0))

# 2. The VTK reader: the depth average of eps_f from the .pvtr of the last snapshot equals the
#    one from the final checkpoint of the same step (both are the solver's values: exact).
run = sys.argv[1]
ckpt = sorted(glob.glob(os.path.join(run, "checkpoints", "checkpoint_*.h5")))[-1]
step = int(os.path.basename(ckpt)[len("checkpoint_"):-3])
pvtr = os.path.join(run, "vtk", f"fluid_{step:012d}.pvtr")
with h5py.File(ckpt, "r") as h:
    values, index = h["gas/eps_f"][()], h["gas/eps_f_index"][()]
import re  # noqa: E402
text = open(os.path.join(run, "case.toml")).read()
cells = [int(v) for v in re.search(r"^cells\s*=\s*\[([^\]]+)\]", text, re.M).group(1).split(",")]
flat = np.zeros(cells[0] * cells[1] * cells[2])
flat[index] = values
ref = flat.reshape(cells[2], cells[1], cells[0]).mean(axis=1)
got = ps.read_snapshot(pvtr)
check(f"VTK eps_f of step {step} equals the checkpoint's ({got.shape[1]} x {got.shape[0]})",
      got.shape == ref.shape and np.array_equal(got, ref))
sys.exit(1 if failed else 0)
