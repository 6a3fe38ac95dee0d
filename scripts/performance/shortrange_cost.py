"""The cost of the short-range sphere term as a share of a step, for 125 spheres with every neighbour pair
inside the lubrication range (issue 13).

The bench's sphere-suspension workload (125 spheres on a 5^3 grid in the Oldroyd-B box, 125,000
particles at --n 50) with the radius raised to 0.45 of the grid spacing: neighbouring surfaces are then
0.1 spacing = 1 dx apart at n = 50, inside the default cut-off 2 dx, so all 300 nearest-neighbour pairs are
lubricated (with repulsion F_rep = 1e-3, tau = 500 if --repulsion). Prints the phase shares of the timed
steps and the sweep and sub-step counts.

    NUMBA_NUM_THREADS=1 .venv/bin/python scripts/performance/shortrange_cost.py \\
        [--n 50] [--steps 5] [--repulsion]
"""

import argparse
import json
import time

from mpi4py import MPI

from sphve.core.simulation import Simulation
from sphve.run import bench
from sphve.scene import load_scene, scene_to_dict


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, default=50)
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("--repulsion", action="store_true")
    ap.add_argument("--pair-search", type=int, default=0, metavar="N",
                    help="instead, time the close-pair search for N random spheres at volume fraction 0.3")
    args = ap.parse_args()
    if args.pair_search:
        return pair_search(args.pair_search)
    data = scene_to_dict(bench._scene("sphere-suspension", args.n))
    spacing = 1.0 / bench.SUSPENSION_GRID
    for sp in data["spheres"]:
        sp["radius"] = 0.45 * spacing
    if args.repulsion:
        data["repulsion"] = {"force": 1e-3, "tau": 500.0}
    sim = Simulation(load_scene(data), MPI.COMM_WORLD)
    sim.step()  # compile / load every kernel
    sim.timers.reset()
    t0 = time.perf_counter()
    for _ in range(args.steps):
        sim.step()
    wall = time.perf_counter() - t0
    sr = next(t for t in sim.terms if hasattr(t, "sweeps"))
    share = {k: v / wall for k, v in sorted(sim.timers.total.items())}
    if MPI.COMM_WORLD.rank == 0:
        rec = {"n_particles": sim.n_total(), "spheres": sim.spheres.n, "s_per_step": wall / args.steps,
               "short_range_share": share.get("short range", 0.0), "sweeps_last": sr.sweeps,
               "substeps_last": sr.substeps_last, "phase_share": share}
        print(json.dumps(rec), flush=True)


def pair_search(n, phi=0.3, reach=0.4):
    """Seconds of one close-pair search (cell list) over n spheres of radius 1 in a periodic cube."""
    import numpy as np

    from sphve.physics.shortrange import close_pairs

    L = (n * 4 / 3 * np.pi / phi) ** (1 / 3)
    rng = np.random.default_rng(0)
    centre, radius = rng.random((n, 3)) * L, np.ones(n)
    box, per = np.full(3, L), np.ones(3, np.bool_)
    close_pairs(centre, radius, box, per, reach)  # compile
    t0 = time.perf_counter()
    pi, _ = close_pairs(centre, radius, box, per, reach)
    print(json.dumps({"spheres": n, "pairs": int(len(pi)), "seconds": time.perf_counter() - t0}), flush=True)


if __name__ == "__main__":
    main()
