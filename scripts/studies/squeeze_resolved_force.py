"""How much of the squeeze resistance SPH resolves at each gap, and which lubrication cut-off completes it.

Two spheres are moved along the exact quasi-steady squeeze trajectory of a constant force F (prescribed
motion, U(s) = F / (6 pi eta a lambda_f(s)), physics.md 8.5) while the SPH force on them (Eq. 7) is
recorded. A perfect scheme needs F_SPH(s) + f(s; s_c) U(s) = F at every gap, f the shifted lubrication
resistance (physics.md 4.1); the script prints (F_SPH + f U)/F - 1 at the validation gaps for several
cut-offs s_c, i.e. minus the relative error of the free squeeze's approach speed to first order.

    NUMBA_NUM_THREADS=2 .venv/bin/python scripts/studies/squeeze_resolved_force.py \\
        [--res 4] [--box 8] [--cs 1.0]
"""

import argparse
import json
import math

import numpy as np
from mpi4py import MPI

from sphve.core.simulation import Simulation
from sphve.physics.shortrange import ShortRangeCoef, lubrication_sphere
from sphve.scene import load_scene
from sphve.validation import analytic
from sphve.validation.shortrange_cases import GAPS, prescribed_squeeze_scene


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--res", type=int, default=4)
    ap.add_argument("--box", type=float, default=8.0)
    ap.add_argument("--cs", type=float, default=None, help="sound speed (default: the case's, U/Ma)")
    ap.add_argument("--s0", type=float, default=1.5)
    ap.add_argument("--rho0", type=float, default=None, help="EOS reference density (default: 0.9 rho)")
    ap.add_argument("--cutoffs", default="0.5,1,1.5,2,2.5,3", help="cut-offs in units of dx")
    ap.add_argument("--boundary-pressure", default=None, choices=("absolute", "balanced"),
                    help="fluid.boundary_pressure (default: the model's)")
    args = ap.parse_args()
    d, F = prescribed_squeeze_scene(args.res, args.box, args.s0, c_s=args.cs, rho0=args.rho0,
                                    boundary_pressure=args.boundary_pressure)
    eta = 1.0
    sim = Simulation(load_scene(d), MPI.COMM_WORLD)
    s = sim.spheres

    def speed(gap):
        return F / (6 * math.pi * eta * analytic.squeeze_pair_factor(1.0 + 0.5 * gap))

    rows = []
    gap = args.s0
    while gap > 0.9 * min(GAPS):
        u = speed(gap)
        s.velocity[0] = [u, 0.0, 0.0]
        s.velocity[1] = [-u, 0.0, 0.0]
        if not sim.have_rates:
            sim.initialise()
        sim.step()
        gap = float(np.linalg.norm(s.centre[1] - s.centre[0]) - 2.0)
        # the SPH force pushing sphere 0 back (along -x), averaged over the pair
        rows.append((gap, speed(gap), 0.5 * (-s.force[0, 0] + s.force[1, 0])))
    rows = np.array(rows)
    dx = 1.0 / args.res
    out = {"res": args.res, "box": args.box, "c_s": sim.scene.fluid.c_s, "rho0": sim.scene.fluid.rho0, "F": F,
           "steps": sim.step_count, "sph_fraction": {}, "combined_error": {}}
    order = np.argsort(rows[:, 0])
    for g in GAPS:
        f_sph = float(np.interp(np.log(g), np.log(rows[order, 0]), rows[order, 2]))
        out["sph_fraction"][g] = f_sph / F
    for c in (float(x) for x in args.cutoffs.split(",")):
        k = ShortRangeCoef(eta, c * dx, 0.25 * c * dx, 1e-5, False, 0.0, 1.0, 5.0, 1e-6, False)
        errs = {}
        for g in GAPS:
            f_sph = out["sph_fraction"][g] * F
            f_lub, _ = lubrication_sphere(g, 1.0, 1.0, k)
            errs[g] = round((f_sph - f_lub * 2 * speed(g)) / F - 1, 4)  # f acts on u_rel.e = -2U
        out["combined_error"][c] = errs
    if MPI.COMM_WORLD.rank == 0:
        print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
