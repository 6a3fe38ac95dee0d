"""The static force between two spheres held fixed in fluid at rest (issue 29): the part of the SPH
interaction that does not depend on velocity. At rest the exact force is zero, so whatever is measured is
an artefact of the discretisation; the pair-le reversal test points to it (the pair is pushed outward both
on the way in and on the way back). One JSON row per gap: the separating force along the line of centres,
(F_1 - F_0) . e_x / 2, over the run's windows, in units of 6 pi eta a^2 gamma (gamma = 1, the pair-le
case's shear scale) and of P0 a^2 (P0 the background pressure c_s^2 (rho - rho0)). Usage (1 rank):

    python scripts/studies/static_pair_force.py --res 3 --gaps 0.3 0.6 1.0 [--steps 1200] \\
        [--box 8 6 6] [--set key=value] >> rows.jsonl

The fluid is pair-le-newtonian's (Re 0.05 at gamma = 1, Ma 0.1 of its images' speed), without shear.
"""

import argparse
import json
import math
import time


def static_force_row(res, gap, steps, box, overrides, windows=4):
    """Run the fixed pair at ``gap`` for ``steps`` and return the row: the separating force's means over
    ``windows`` equal windows (the last is the measurement, the spread says whether it is steady)."""
    import numpy as np
    from mpi4py import MPI

    from sphve.core.simulation import Simulation
    from sphve.run.loop import advance_guarded
    from sphve.scene import load_scene
    from sphve.validation.shortrange_cases import pair_le_scene

    d = pair_le_scene(res, 0.0, box=tuple(box))
    d.pop("shear")
    d["name"] = "static-pair"
    L = d["domain"]["size"]
    c = [0.5 * L[0], 0.5 * L[1], 0.5 * L[2]]
    d["spheres"] = [{"centre": [c[0] - 1 - gap / 2, c[1], c[2]], "radius": 1.0, "motion": "fixed"},
                    {"centre": [c[0] + 1 + gap / 2, c[1], c[2]], "radius": 1.0, "motion": "fixed"}]
    d["time"] = {"t_end": 1e9}
    scene = load_scene(d, tuple(overrides))
    sim = Simulation(scene, MPI.COMM_WORLD)
    sim.initialise()
    hist = []
    t0 = time.perf_counter()
    advance_guarded(sim, steps=steps,
                    each=lambda s: hist.append(0.5 * (s.spheres.force[1, 0] - s.spheres.force[0, 0])))
    fl = scene.fluid
    h = np.asarray(hist)
    means = [float(w.mean()) for w in np.array_split(h, windows)]
    visc = 6 * math.pi * fl.eta  # 6 pi eta a (gamma a), a = gamma = 1
    p0 = fl.c_s ** 2 * (fl.rho - fl.rho0)
    return {"case": "static-pair-force", "res": res, "gap": gap, "box": list(box), "steps": sim.step_count,
            "t": sim.t, "dt": sim.dt, "eta": fl.eta, "c_s": fl.c_s, "P0": p0, "set": list(overrides),
            "F_sep": means[-1], "F_sep_visc": means[-1] / visc, "F_sep_P0": means[-1] / p0,
            "windows_visc": [m / visc for m in means], "wall_s": round(time.perf_counter() - t0, 1)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--res", type=int, default=3, help="a/dx")
    ap.add_argument("--gaps", type=float, nargs="+", default=[0.3, 0.6, 1.0], help="surface gaps / a")
    ap.add_argument("--steps", type=int, default=1200)
    ap.add_argument("--box", type=float, nargs=3, default=[8.0, 6.0, 6.0], help="box / a")
    ap.add_argument("--set", action="append", default=[], help="scene override key=value (repeatable)")
    args = ap.parse_args()
    from mpi4py import MPI
    for gap in args.gaps:
        row = static_force_row(args.res, gap, args.steps, args.box, args.set)
        if MPI.COMM_WORLD.rank == 0:
            print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
