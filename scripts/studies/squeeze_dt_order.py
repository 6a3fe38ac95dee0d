"""Time-step convergence order of the sphere step with lubrication (issue 13), on squeeze-pair.

Two spheres squeezed by constant forces from s0 = 0.3 a (inside the lubrication range) in a 6a periodic box
at a/dx = 4, run to the same time T at dt = f x the automatic dt for f = 1, 1/2, 1/4, 1/8; the gap at T of
successive levels differ by ~C dt^p, so the observed order is log2 of the ratio of successive differences.

    NUMBA_NUM_THREADS=2 .venv/bin/python scripts/studies/squeeze_dt_order.py \\
        [--factors 1,0.5,0.25,0.125] [--t 8]
"""

import argparse
import json
import math

from mpi4py import MPI

from sphve.core.simulation import Simulation
from sphve.scene import load_scene
from sphve.validation.shortrange_cases import squeeze_scene


def gap_at(t_end, dt, s0=0.3):
    d, _ = squeeze_scene(res=4, box=6, s0=s0)
    d["time"] = {"t_end": t_end, "dt": dt}
    sim = Simulation(load_scene(d), MPI.COMM_SELF)
    sim.initialise()
    n = round(t_end / dt)
    for _ in range(n):
        sim.step()
    s = sim.spheres
    return float(((s.centre[1] - s.centre[0]) ** 2).sum() ** 0.5 - 2.0), n


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--factors", default="1,0.5,0.25,0.125")
    ap.add_argument("--t", type=float, default=8.0)
    args = ap.parse_args()
    d, _ = squeeze_scene(res=4, box=6, s0=0.3)
    d["time"] = {"t_end": args.t}
    auto = Simulation(load_scene(d), MPI.COMM_SELF).dt
    rows = []
    for f in (float(x) for x in args.factors.split(",")):
        dt = args.t / math.ceil(args.t / (f * auto))
        gap, n = gap_at(args.t, dt)
        rows.append({"factor": f, "dt": dt, "steps": n, "gap_at_T": gap})
        print(json.dumps(rows[-1]), flush=True)
    g = [r["gap_at_T"] for r in rows]
    for k in range(len(g) - 2):  # successive differences halve as 2^-p for an order-p scheme
        d1, d2 = abs(g[k] - g[k + 1]), abs(g[k + 1] - g[k + 2])
        print(json.dumps({"dt": rows[k]["dt"], "difference": d1, "next_difference": d2,
                          "observed_order": math.log2(d1 / d2) if d2 > 0 else None}), flush=True)


if __name__ == "__main__":
    main()
