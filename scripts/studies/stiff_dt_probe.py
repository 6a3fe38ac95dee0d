"""Why the stiff short-range cell bounds the viscous factor (issue 31): one stiff cell of
`sphve validate stiff-short-range` stepped at a dt factor f with no time-step control and no guards, so
that a growing instability shows instead of being stopped.

Every ``--every`` steps one line: step, time, dt, the largest particle acceleration (and where), what
Morris's acceleration limit 0.25 sqrt(h/max|a|) would be, the largest density error and the sphere centres.

    NUMBA_NUM_THREADS=1 .venv/bin/python scripts/studies/stiff_dt_probe.py --factor 1.5 --steps 270
"""

import argparse

import numpy as np
from mpi4py import MPI

from sphve.core.simulation import Simulation
from sphve.core.timestep import factor_overrides
from sphve.run import smoke
from sphve.scene import load_scene
from sphve.validation.shortrange_cases import stiff_scene


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--kind", default="repulsion", choices=["repulsion", "push", "close"])
    ap.add_argument("--factor", type=float, default=1.0, help="every limit of the automatic dt x this")
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--every", type=int, default=30)
    args = ap.parse_args()
    d, _ = stiff_scene(args.kind)
    sim = Simulation(load_scene(d, factor_overrides(args.factor)), MPI.COMM_SELF)
    sim.initialise()
    h, rho0 = sim.coef.h, sim.scene.fluid.rho
    for k in range(1, args.steps + 1):
        try:
            sim.step()
        except smoke.SmokeStop:  # the shortened form (SPHVE_SMOKE): it ran, nothing measured
            print(f"smoke run (SPHVE_SMOKE): stopped after step {sim.step_count}")
            return 0
        if k % args.every == 0 or k == args.steps:
            a = sim.p["a"]
            am = np.sqrt(np.einsum("ij,ij->i", a, a))
            i = int(am.argmax())
            fl = sim.fluid_mask()
            drho = float(np.abs(sim.mass * sim.p["d"][fl] / rho0 - 1).max())
            limit = 0.25 * np.sqrt(h / am[i])
            print(f"step {k} t {sim.t:.3f} dt {sim.dt:.4g} max|a| {am[i]:.3g} at "
                  f"{np.round(sim.p['x'][i], 2).tolist()} (limit 0.25 sqrt(h/max|a|) {limit:.3g}) "
                  f"max|rho/rho0 - 1| {drho:.3f} centres {np.round(sim.spheres.centre, 3).tolist()}",
                  flush=True)


if __name__ == "__main__":
    raise SystemExit(main())
