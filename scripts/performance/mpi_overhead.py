"""The software cost of one MPI call from Python on this machine: sigma for
scripts/performance/scaling_model.py.

    mpiexec -n 2 .venv/bin/python scripts/performance/mpi_overhead.py [--reps 2000] [--json]

Times, between two ranks of one node (shared memory: no network in the figures), a Sendrecv of 8 bytes
(what an mpi4py call costs: Python, argument checks, the MPI library's own path), an Allreduce of one
float64 (a reduction), an Alltoall of one int64 per rank (the migration's counts) and a Sendrecv of
2 MB (the halo's size per stage at 125,000 particles per rank: the copy bandwidth of the node). Medians
of repeated blocks after a warm-up; a Barrier before each block so that neither rank waits for the
other inside the timed calls.
"""

import argparse
import json
import statistics
import time

import numpy as np
from mpi4py import MPI


def _timed(comm, fn, reps, blocks=7):
    """Median seconds per call of fn over ``blocks`` blocks of ``reps`` calls (rank 0's view)."""
    for _ in range(max(1, reps // 10)):
        fn()
    out = []
    for _ in range(blocks):
        comm.Barrier()
        t0 = time.perf_counter()
        for _ in range(reps):
            fn()
        out.append((time.perf_counter() - t0) / reps)
    return statistics.median(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=2000)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    comm = MPI.COMM_WORLD
    if comm.size != 2:
        raise SystemExit("run on two ranks: mpiexec -n 2 ...")
    peer = 1 - comm.rank
    small_s, small_r = np.zeros(1), np.zeros(1)
    big_s, big_r = np.zeros(2_000_000 // 8), np.zeros(2_000_000 // 8)
    cnt_s, cnt_r = np.zeros(2, np.int64), np.zeros(2, np.int64)
    res = {
        "sendrecv_8B_s": _timed(comm, lambda: comm.Sendrecv(small_s, peer, 1, small_r, peer, 1), args.reps),
        "allreduce_8B_s": _timed(comm, lambda: comm.Allreduce(small_s, small_r, op=MPI.MAX), args.reps),
        "alltoall_8B_s": _timed(comm, lambda: comm.Alltoall(cnt_s, cnt_r), args.reps),
        "sendrecv_2MB_s": _timed(comm, lambda: comm.Sendrecv(big_s, peer, 2, big_r, peer, 2),
                                 max(10, args.reps // 50)),
    }
    res["copy_bandwidth_GB_per_s"] = 2e-3 / max(res["sendrecv_2MB_s"] - res["sendrecv_8B_s"], 1e-12)
    res["mpi"] = MPI.Get_library_version().splitlines()[0]
    if comm.rank == 0:
        if args.json:
            print(json.dumps(res))
        else:
            for k, v in res.items():
                print(f"{k:24s} {v * 1e6:.3g} us" if k.endswith("B_s") else f"{k:24s} {v}")


if __name__ == "__main__":
    main()
