"""A hash of the state after N steps of every built-in scene, one JSON line each: positions, velocities,
accelerations, number densities (and conformations) of the owned particles in global-id order, and the
spheres' centres, velocities and spins. A refactoring that should not change the numbers must leave every
hash as it was (issue 30). Scenes above `SPHVE_SMOKE_PARTICLES` lattice sites are coarsened as a smoke run
coarsens them (set SPHVE_SMOKE above N so that its cap never stops the run).

    SPHVE_SMOKE=1000 NUMBA_NUM_THREADS=1 python scripts/checks/state_hash.py --steps 5 > before.jsonl
"""

import argparse
import hashlib
import json
from importlib import resources

import numpy as np
from mpi4py import MPI

from sphve.core.simulation import Simulation
from sphve.scene import load_scene


def state_hash(sim):
    """SHA-256 (16 hex digits) of this rank's owned rows in gid order and of the spheres (1 rank)."""
    n = sim.n_owned
    order = np.argsort(sim.p["gid"][:n])
    h = hashlib.sha256()
    for key in ("x", "v", "a", "d", "c"):
        if key in sim.p:
            h.update(np.ascontiguousarray(sim.p[key][:n][order]).tobytes())
    if sim.spheres is not None:
        for a in (sim.spheres.centre, sim.spheres.velocity, sim.spheres.omega):
            h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:16]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("scenes", nargs="*", help="built-in scene names (default: all)")
    args = ap.parse_args()
    names = args.scenes or sorted(p.name[:-5] for p in resources.files("sphve").joinpath("scenes").iterdir()
                                  if p.name.endswith(".toml"))
    for name in names:
        sim = Simulation(load_scene(name), MPI.COMM_SELF)
        sim.initialise()
        for _ in range(args.steps):
            sim.step()
        print(json.dumps({"scene": name, "steps": args.steps, "n": sim.n_owned, "hash": state_hash(sim)}),
              flush=True)


if __name__ == "__main__":
    main()
