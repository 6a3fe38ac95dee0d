"""squeeze-pair in free motion at a chosen resolution, box, start gap and lubrication cut-off: the approach
speed against the exact two-sphere resistance at every gap of the full case (1 a ... 0.01 a).

The full `sphve validate squeeze-pair` (a/dx = 5, 10a box, from 2.5 a) takes ~1.3 h on 2 ranks; this runs
the same measure on a smaller set-up (e.g. a/dx = 4, 8a box, from 1.5 a: ~20 min on one core).

    NUMBA_NUM_THREADS=1 .venv/bin/python scripts/squeeze_free.py [--res 4] [--box 8] [--s0 1.5] [--cutoff 2]
"""

import argparse
import json

import numpy as np
from mpi4py import MPI

from sphve.validation.shortrange_cases import GAPS, squeeze_errors, squeeze_run


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--res", type=int, default=4)
    ap.add_argument("--box", type=float, default=8.0)
    ap.add_argument("--s0", type=float, default=1.5)
    ap.add_argument("--cutoff", type=float, default=2.0, help="lubrication cut-off in dx")
    ap.add_argument("--samples", help="also write the (t, gap, approach speed) samples to this .npy file")
    args = ap.parse_args()
    over = (f"lubrication.cutoff={args.cutoff}",)
    sim, samples, F = squeeze_run("squeeze-pair", MPI.COMM_WORLD, args.res, args.box, GAPS, over, s0=args.s0)
    rows = squeeze_errors(samples, F, sim.scene.fluid.eta, GAPS, wall=False)
    if MPI.COMM_WORLD.rank == 0:
        if args.samples:
            np.save(args.samples, samples)
        print(json.dumps({"res": args.res, "box": args.box, "s0": args.s0, "cutoff_dx": args.cutoff,
                          "steps": sim.step_count, "min_gap": float(samples[:, 1].min()),
                          "errors": {str(r["gap"]): (None if r["error"] is None else round(r["error"], 4))
                                     for r in rows}}), flush=True)


if __name__ == "__main__":
    main()
