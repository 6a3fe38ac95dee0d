"""Candidates scanned, segment visits and pairs of one pair pass, per rank: what a domain split adds.

    mpiexec -n P .venv/bin/python scripts/performance/pair_candidates.py [N_SIDE] [WORKLOAD|SCENE] [--both]

Counts, for the bench workload (sphve.run.bench) at N_SIDE^3 particles (or a built-in scene as it is), what
the pair kernels of this rank visit: candidates (the trimmed column ranges, `neighbours.segment_range`),
segment visits, pairs within r_cut (and of those, the pairs with a ghost partner) and home cells, with the
rank's cell grid. Compared with the 1-rank figures halved, they show the work a split adds: the owned-ghost
pairs that both ranks evaluate (and a 1-rank periodic box evaluates twice, once from each side of its
images) and the wider cells of a subdomain whose width is not a multiple of r_cut/2. "once" is what a pass
that evaluated each owned-ghost pair on one side only would do (pairs - ghost pairs / 2) where the pass is
the double one: the simulation's, or with --both the rule of both sides forced (`core.pair_rule` off) for
comparison. """

import sys

from mpi4py import MPI
from numba import njit

from sphve.core.neighbours import home_segments, new_segments, segment_range
from sphve.core.simulation import Simulation
from sphve.run.bench import WORKLOADS, _scene
from sphve.scene import load_scene


@njit(cache=True)
def visit_counts(table, pos, perm, n_owned, r_cut):
    """(candidates, segment visits, pairs, pairs with a ghost, home cells) of one pass over the home cells of
    ``table`` (perm: sorted -> row; rows from n_owned on are ghosts)."""
    xs, ys, zs = pos.xs, pos.ys, pos.zs
    rc2 = r_cut * r_cut
    home = table.home
    seg = new_segments(table.k)
    cand = visits = pairs = ghost = 0
    for h in range(home.shape[0]):
        c = home[h]
        ns = home_segments(c, table, seg)
        for i in range(table.start[c], table.start[c + 1]):
            for s in range(ns):
                b, e = segment_range(i, s, seg, xs[i], ys[i], zs[i], zs, rc2)
                cand += e - b
                visits += 1
                for j in range(b, e):
                    if (xs[i] - xs[j]) ** 2 + (ys[i] - ys[j]) ** 2 + (zs[i] - zs[j]) ** 2 < rc2:
                        pairs += 1
                        if perm[j] >= n_owned:
                            ghost += 1
    return cand, visits, pairs, ghost, home.shape[0]


def main():
    args = [a for a in sys.argv[1:] if a != "--both"]
    n = int(args[0]) if args else 50
    workload = args[1] if len(args) > 1 else "oldroyd-b-box"
    comm = MPI.COMM_WORLD
    scene = _scene(workload, n) if workload in WORKLOADS else load_scene(workload)
    sim = Simulation(scene, comm)
    if "--both" in sys.argv:
        sim.once = None  # the rule of both sides: every owned-ghost pair on each of its ranks
    sim.initialise()
    halo, _, place = sim.ghosts([], [])
    cols = sim.columns(halo, place)
    cand, visits, pairs, ghost, homes = visit_counts(cols.table, cols.pos, cols.perm, sim.n_owned, sim.r_cut)
    rows = comm.gather((comm.rank, sim.n_owned, halo.n_total, cand, visits, pairs, ghost, homes,
                        sim.grid.size.tolist()))
    if comm.rank == 0:
        rule = "one side (core.pair_rule)" if cols.table.once else "both sides"
        print(f"owned-ghost pairs evaluated on {rule}")
        for r in rows:
            once = "" if cols.table.once else f"; once {r[5] - r[6] // 2:,}"
            print(f"rank {r[0]} of {comm.size}: owned {r[1]:,}, rows {r[2]:,}, candidates {r[3]:,}, "
                  f"segment visits {r[4]:,}, pairs {r[5]:,} (with a ghost {r[6]:,}{once}), "
                  f"home cells {r[7]:,}, cell size {r[8]}")


if __name__ == "__main__":
    main()
