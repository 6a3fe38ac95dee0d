"""Per-rank communication counts and phase times of `sphve bench` workloads on any rank count.

    mpiexec -n P .venv/bin/python scripts/performance/comm_counts.py [--n 40] [--steps 4] \
        [--workloads oldroyd-b-box,sphere-suspension] >> docs/data/scaling-counts.jsonl

One JSON line per rank and workload: owned particles, ghosts (remote and periodic self-images), pairs
evaluated (at least one owned), and per step the halo messages and bytes, the rows that migrated and the ranks
they went to, the collectives and their bytes, the seconds inside those MPI calls (with --probe: split into
the wait for the other ranks and the transfer; decomposition.stats), and the phase times. The counts are
exact on any machine; the times mean something only without oversubscription (P <= cores) and on a quiet
machine (each row carries the 1-minute load average). The inputs of scripts/performance/scaling_model.py.
"""

import argparse
import json
import os
import sys
import time

from mpi4py import MPI

from sphve.core.neighbours import count_pairs
from sphve.core.simulation import Simulation
from sphve.run.bench import _scene


def measure(workload, n, steps, comm, probe=False):
    """This rank's counts over ``steps`` steps after one warm-up step (collective); with ``probe`` every
    MPI call waits in a Barrier first, which splits its time into waiting for the other ranks and the
    transfer itself (decomposition.stats)."""
    sim = Simulation(_scene(workload, n), comm)
    sim.initialise()
    sim.step()
    dec = sim.decomp
    dec.stats.probe = probe
    dec.stats.reset()
    sim.timers.reset()
    dec.barrier()
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step()
    wall = time.perf_counter() - t0
    per_step = {k: v / steps for k, v in dec.stats.as_dict().items()}
    halo, _, place = sim.ghosts([], [])
    remote = sum(st.count for st in halo.stages if not st.local)
    cols = sim.columns(halo, place)
    pairs = int(count_pairs(cols.table, cols.pos, sim.r_cut))
    return {"workload": workload, "n_side": n, "ranks": dec.size, "rank": dec.rank, "dims": list(dec.dims),
            "sub_length": (dec.sub_hi - dec.sub_lo).tolist(), "dx": sim.dx, "r_cut": sim.r_cut,
            "owned": sim.n_owned, "ghosts_remote": int(remote), "ghosts_local": int(halo.n_ghost - remote),
            "pairs": pairs, "stages_remote": sum(1 for st in halo.stages if not st.local),
            "per_step": per_step, "phase_s_per_step": {k: v / steps for k, v in sim.timers.total.items()},
            "wall_s_per_step": wall / steps, "probe": probe, "load_average": os.getloadavg()[0]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=40)
    ap.add_argument("--steps", type=int, default=4)
    ap.add_argument("--workloads", default="oldroyd-b-box,sphere-suspension")
    ap.add_argument("--probe", action="store_true",
                    help="a Barrier before every MPI call: per-rank wait against transfer time")
    args = ap.parse_args(argv)
    comm = MPI.COMM_WORLD
    for w in args.workloads.split(","):
        # pickled, once per workload: off the hot path
        rows = comm.gather(measure(w, args.n, args.steps, comm, args.probe))
        if comm.rank == 0:
            for r in rows:
                print(json.dumps(r), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
