"""Parallel efficiency on a noisy machine: 1-way and 2-way runs interleaved in one job, medians of rounds.

Separate processes measured minutes apart see different machine load (on the shared development VM
a 1-thread run moves by up to 2x from one minute to the next), so `sphve bench` efficiencies scatter
widely. Here both variants live side by side and alternate every few steps:

  threads: NUMBA_NUM_THREADS=2 python scripts/performance/scaling_interleaved.py threads [N_SIDE] [ROUNDS]
           one process, one Simulation per thread count, numba.set_num_threads switched per block;
  ranks:   mpiexec -n 2 python scripts/performance/scaling_interleaved.py ranks [N_SIDE] [ROUNDS]
           the 2-rank Simulation on COMM_WORLD, and a 1-rank one on rank 0's COMM_SELF while rank 1
           waits in a sleeping poll (so it does not spin on the shared cores).

Each round times a block of steps of each variant; the efficiency of a round is T1 / (2 T2), and the
median over rounds is printed with every round's figure.
"""

import statistics
import sys
import time

import numba
from mpi4py import MPI

from sphve.core.simulation import Simulation
from sphve.run import smoke
from sphve.run.bench import _scene

BLOCK = 3  # steps per timed block


def _block(sim):
    t0 = time.perf_counter()
    for _ in range(BLOCK):
        sim.step()
    return (time.perf_counter() - t0) / BLOCK


def _idle_barrier(comm):
    """A barrier that sleeps while it waits (a spinning MPI barrier would steal the other core)."""
    req = comm.Ibarrier()
    while not req.Test():
        time.sleep(0.001)


def threads(n, rounds):
    sims = {}
    for nt in (1, 2):
        numba.set_num_threads(nt)
        sims[nt] = Simulation(_scene("oldroyd-b-box", n), MPI.COMM_SELF)
        sims[nt].step()
    t = {1: [], 2: []}
    for _ in range(rounds):
        for nt in (1, 2):
            numba.set_num_threads(nt)
            t[nt].append(_block(sims[nt]))
    return t


def ranks(n, rounds):
    world = MPI.COMM_WORLD
    if world.size != 2:
        raise SystemExit("ranks mode needs mpiexec -n 2")
    two = Simulation(_scene("oldroyd-b-box", n), world)
    two.step()
    one = None
    if world.rank == 0:
        one = Simulation(_scene("oldroyd-b-box", n), MPI.COMM_SELF)
        one.step()
    t = {1: [], 2: []}
    for _ in range(rounds):
        _idle_barrier(world)
        t0 = time.perf_counter()
        for _ in range(BLOCK):
            two.step()
        _idle_barrier(world)
        t[2].append((time.perf_counter() - t0) / BLOCK)
        if world.rank == 0:
            t[1].append(_block(one))
        _idle_barrier(world)
    return t if world.rank == 0 else None


def main():
    mode = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 50
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 9
    n, rounds = smoke.own_sizes(n=(n, 12), rounds=(rounds, 1)).values()
    t = {"threads": threads, "ranks": ranks}[mode](n, rounds)
    if t is None:
        return
    eff = [a / (2 * b) for a, b in zip(t[1], t[2], strict=True)]
    print(f"{mode}: N = {n**3}, blocks of {BLOCK} steps")
    print("1-way s/step", [round(x, 3) for x in t[1]])
    print("2-way s/step", [round(x, 3) for x in t[2]])
    print("efficiency per round", [round(x, 3) for x in eff], f"median {statistics.median(eff):.3f}")


if __name__ == "__main__":
    main()
