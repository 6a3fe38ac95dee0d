"""The fluid's residual currents next to a sphere at rest in settle-floor's closed box (issue 29): the
sphere held fixed at the gap where the repulsion balances its net weight, the fluid started at rest on the
lattice. Whatever moves is the fluid particles relaxing around the sphere (the box without the sphere stays
at rest to round-off); how fast it decays says how long settle-floor would have to rest for its 1e-3
criterion. One JSON row every ``--every`` steps: t, largest and rms fluid speed over the settling speed U,
and where the largest is (r - a from the centre, z). Usage (1 rank):

    python scripts/studies/settle_currents.py --steps 3000 [--motion fixed|free] [--set key=value]
"""

import argparse
import json
import math


def main():
    import numpy as np
    from mpi4py import MPI

    from sphve.core.simulation import Simulation
    from sphve.run.loop import advance_guarded
    from sphve.scene import load_scene
    from sphve.validation.shortrange_cases import SETTLE, equilibrium_gap, settle_scene

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--every", type=int, default=250)
    ap.add_argument("--motion", default="fixed", choices=["fixed", "free"])
    ap.add_argument("--set", action="append", default=[], help="scene override key=value (repeatable)")
    args = ap.parse_args()
    U = SETTLE["U"]
    d, F = settle_scene(SETTLE["res"], SETTLE["box"], 1.0, U, SETTLE["ma"], SETTLE["tau"], closed=True)
    s_eq = equilibrium_gap(F, F, SETTLE["tau"])
    sp = d["spheres"][0]
    sp["centre"][2] = 1.0 + s_eq
    sp["motion"] = args.motion
    if args.motion == "fixed":
        sp.pop("force")
        sp.pop("density")
    sim = Simulation(load_scene(d, tuple(args.set)), MPI.COMM_WORLD)
    sim.initialise()

    def report(sim):
        if sim.step_count % args.every:
            return
        fl = sim.fluid_mask()
        v = np.linalg.norm(sim.p["v"][fl], axis=1)
        i = int(np.argmax(v))
        x = sim.p["x"][fl][i]
        row = {"case": "settle-currents", "motion": args.motion, "set": args.set, "step": sim.step_count,
               "t": sim.t, "max_over_U": float(v.max() / U),
               "rms_over_U": math.sqrt(float((v ** 2).mean())) / U,
               "max_at_r_minus_a": float(np.linalg.norm(x - sim.spheres.centre[0]) - 1.0),
               "max_at_z": float(x[2]), "gap": float(sim.spheres.centre[0, 2] - 1.0), "gap_balance": s_eq}
        print(json.dumps(row), flush=True)

    advance_guarded(sim, steps=args.steps, each=report)


if __name__ == "__main__":
    main()
