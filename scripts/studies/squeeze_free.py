"""squeeze-pair (or, with --wall, squeeze-wall) in free motion at a chosen resolution, box, start gap and
lubrication form: the approach speed against the exact resistance at every gap of the full case (1 a ...
0.01 a) and at the gaps in units of dx where the calibrated correction changes (0.9, 1.1, 2, 2.5 dx).

The full `sphve validate squeeze-pair` (a/dx = 5, 10a box, from 2.5 a) takes ~1.3 h on 2 ranks; this runs
the same measure on the study set-up (a/dx = 4, 8a box, from 1.5 a: ~5 min on 2 ranks).

    NUMBA_NUM_THREADS=1 mpiexec.openmpi -n 2 .venv/bin/python scripts/studies/squeeze_free.py \\
        [--res 4] [--box 8] [--s0 1.5] [--wall] [--form calibrated|shifted] [--cutoff 2]
"""

import argparse
import json

import numpy as np
from mpi4py import MPI

from sphve.validation.shortrange_cases import GAPS, squeeze_errors, squeeze_run

#: The extra gaps, in units of dx: either side of 1 dx, and where the calibrated correction tapers off.
DX_GAPS = (0.9, 1.1, 2.0, 2.5)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--res", type=int, default=4)
    ap.add_argument("--box", type=float, default=8.0)
    ap.add_argument("--s0", type=float, default=1.5)
    ap.add_argument("--wall", action="store_true", help="a sphere onto the floor of a z-channel")
    ap.add_argument("--form", default=None, choices=("calibrated", "shifted"),
                    help="lubrication.form (default: the model's)")
    ap.add_argument("--cutoff", type=float, default=None, help="lubrication cut-off in dx (default: 2)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="scene overrides, e.g. fluid.c_s=2 (repeatable)")
    ap.add_argument("--samples", help="also write the (t, gap, approach speed) samples to this .npy file")
    args = ap.parse_args()
    over = []
    if args.cutoff is not None:
        over.append(f"lubrication.cutoff={args.cutoff}")
    if args.form is not None:
        over.append(f"lubrication.form={args.form}")
    over.extend(args.set)
    dx = 1.0 / args.res
    extra = tuple(round(g * dx, 6) for g in DX_GAPS)
    gaps = tuple(sorted(set(GAPS) | set(extra), reverse=True))
    case = "squeeze-wall" if args.wall else "squeeze-pair"
    sim, samples, F = squeeze_run(case, MPI.COMM_WORLD, args.res, args.box, gaps, tuple(over), wall=args.wall,
                                  s0=args.s0)
    rows = squeeze_errors(samples, F, sim.scene.fluid.eta, gaps, wall=args.wall)
    n_particles = sim.n_total()  # collective: every rank
    if MPI.COMM_WORLD.rank == 0:
        if args.samples:
            np.save(args.samples, samples)
        lub = sim.scene.lubrication
        print(json.dumps({"case": case, "res": args.res, "box": args.box, "s0": args.s0, "form": lub.form,
                          "cutoff_dx": lub.cutoff, "c_s": sim.scene.fluid.c_s,
                          "rho0": sim.scene.fluid.rho0, "overrides": args.set, "steps": sim.step_count,
                          "n_particles": n_particles,
                          "ranks": sim.decomp.size, "min_gap": float(samples[:, 1].min()),
                          "errors": {str(r["gap"]): (None if r["error"] is None else round(r["error"], 4))
                                     for r in rows},
                          "dx_gaps": {str(g): str(round(g * dx, 6)) for g in DX_GAPS}}), flush=True)


if __name__ == "__main__":
    main()
