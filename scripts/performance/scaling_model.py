"""A latency-bandwidth model of sphve's step on P ranks, calibrated by exact per-rank counts, and its
strong/weak-scaling and benchmark predictions for a cluster.

    .venv/bin/python scripts/performance/scaling_model.py [--counts docs/data/scaling-counts.jsonl]
        [--alpha 1.5e-6] [--beta 1e10] [--sigma S] [--png docs/performance-scaling.png] [--json]

Model of one step of a rank (nothing overlapped: today's halo is blocking Sendrecv):

    T(P) = t_pair * pairs(P) + t_row * rows(P)                compute, incl. the owned-ghost pairs
         + m(P) * (alpha + sigma) + B(P) / beta               halo: messages and bytes
         + c * (2 alpha log2 P + sigma)                        reductions (recursive doubling)
         + alpha log2 P + 8 P / beta + sigma                   the migration's Alltoall of counts

with the subdomain of the process grid that decomposition.layout.auto_dims picks: owned n = rho V_sub,
remote ghosts g = rho [prod(s_i + 2w [split_i]) - V_sub], periodic self-images l likewise, pairs = a n + b
(g + l), m = (messages per remote stage) x (2 per split direction), B = (bytes per ghost per step) x g.
Calibrated from the counts (scripts/performance/comm_counts.py, exact on any machine): a, b (least squares
over every rank of every P), messages per stage, bytes per ghost, collectives c per step. t_row: the per-row
work outside the pair kernels and MPI calls (halo set-up and packing, cell sort, gathers, integration; the
1-rank rows' step time less their kernel phases, per owned + ghost row). t_pair: the measured 1-rank time
per particle-step (sphve/data/throughput.json), less t_row's share, over the pairs per particle of the
1-rank count. alpha, beta: a typical InfiniBand (HDR, MPI small-message latency ~1.5 us, ~10 GB/s per rank
pair effective); sigma: the software cost of one MPI call from Python (mpi4py and the library's own path),
measured between two ranks of this machine by scripts/performance/mpi_overhead.py
(docs/data/mpi-overhead.json: the median of an 8-byte Sendrecv, Allreduce and Alltoall). """

import argparse
import json
import math
import sys

import numpy as np

from decomposition.layout import auto_dims
from sphve.core import lattice
from sphve.run.resources import measured, particle_kinds, plan
from sphve.scene import load_scene

PS = (1, 2, 8, 64, 512, 4096)
BENCHMARKS = ("rotation", "migration", "pair", "sedimentation")


def read_counts(path):
    rows = [json.loads(x) for x in open(path) if x.startswith("{")]
    if not rows:
        raise SystemExit(f"{path}: no count rows (run scripts/performance/comm_counts.py first)")
    return rows


def calibrate(rows, workload):
    """The model constants of one workload from its count rows."""
    rs = [r for r in rows if r["workload"] == workload]
    A = np.array([[r["owned"], r["ghosts_remote"] + r["ghosts_local"]] for r in rs], dtype=float)
    y = np.array([r["pairs"] for r in rs], dtype=float)
    (a, b), *_ = np.linalg.lstsq(A, y, rcond=None)
    fit_err = float(np.max(np.abs(A @ [a, b] - y) / y))
    remote = [r for r in rs if r["stages_remote"]]
    per_stage = float(np.mean([r["per_step"]["halo_messages"] / r["stages_remote"] for r in remote]))
    per_ghost = float(np.mean([r["per_step"]["halo_bytes"] / r["ghosts_remote"] for r in remote]))
    # the reductions per step, less the migration's Alltoall and Alltoallv (modelled on their own)
    colls = float(np.mean([r["per_step"]["collectives"] - 2 * (r["ranks"] > 1) for r in rs]))
    one = [r for r in rs if r["ranks"] == 1]
    pairs_per_particle = one[0]["pairs"] / one[0]["owned"] if one else a
    two = [r for r in remote if r["ranks"] == 2]
    sigma = None
    if two:
        waiting = ("ghost exchange", "migration", "reductions")
        comm_s = [sum(r["phase_s_per_step"].get(k, 0.0) for k in waiting) for r in two]
        msgs = [r["per_step"]["halo_messages"] + r["per_step"]["collectives"] for r in two]
        sigma = float(np.median(np.array(comm_s) / np.array(msgs)))
    kernels = ("density", "forces", "boundary pairs")
    rest = [(r["wall_s_per_step"] - sum(r["phase_s_per_step"].get(k, 0.0) for k in kernels))
            / (r["owned"] + r["ghosts_remote"] + r["ghosts_local"]) for r in one]
    t_row = float(np.median(rest)) if one else 0.0
    rows_per_owned = ((one[0]["owned"] + one[0]["ghosts_local"]) / one[0]["owned"]) if one else 1.0
    return {"a": float(a), "b": float(b), "fit_max_rel_err": fit_err, "messages_per_stage": per_stage,
            "bytes_per_ghost": per_ghost, "collectives": colls, "pairs_per_particle_1": pairs_per_particle,
            "sigma_exchange_upper": sigma, "t_row": t_row, "rows_per_owned_1": rows_per_owned,
            "n_rows": len(rs)}


def measured_sigma(path):
    """sigma from scripts/performance/mpi_overhead.py's JSON: the median of its three small-call costs."""
    try:
        o = json.loads(open(path).read())
    except FileNotFoundError as err:
        msg = f"{path}: missing (run scripts/performance/mpi_overhead.py --json on 2 ranks, or give --sigma)"
        raise SystemExit(msg) from err
    return float(np.median([o["sendrecv_8B_s"], o["allreduce_8B_s"], o["alltoall_8B_s"]]))


def geometry(length, periodic, dx, w, P):
    """(dims, owned, remote ghosts, local images, remote stages) of one rank for the box ``length``."""
    dims = auto_dims(P, np.asarray(length, dtype=float), w)
    s = np.asarray(length, dtype=float) / dims
    rho = 1.0 / dx ** 3
    split = np.array([d > 1 for d in dims])
    per = np.array(periodic, dtype=bool)
    v = float(np.prod(s))
    with_remote = float(np.prod(s + 2 * w * split))
    with_all = float(np.prod(s + 2 * w * (split | per)))
    return dims, rho * v, rho * (with_remote - v), rho * (with_all - with_remote), 2 * int(split.sum())


def step_time(cal, t_pair, length, periodic, dx, w, P, alpha, beta, sigma):
    """Model seconds of one step on P ranks and its parts."""
    dims, n, g, loc, stages = geometry(length, periodic, dx, w, P)
    pairs = cal["a"] * n + cal["b"] * (g + loc)
    comp = t_pair * pairs + cal["t_row"] * (n + g + loc)
    m = cal["messages_per_stage"] * stages
    halo = m * (alpha + sigma) + cal["bytes_per_ghost"] * g / beta
    logp = math.log2(P) if P > 1 else 0.0
    red = cal["collectives"] * (2 * alpha * logp + sigma) if P > 1 else 0.0
    mig = (alpha * logp + 8 * P / beta + sigma) if P > 1 else 0.0
    return {"P": P, "dims": list(map(int, dims)), "owned": n, "ghosts": g, "images": loc,
            "compute_s": comp, "halo_s": halo, "reduce_s": red, "migrate_s": mig,
            "step_s": comp + halo + red + mig}


def box_of(scene):
    lo, hi = lattice.global_box(scene)
    return (hi - lo).tolist(), scene.periodic, scene.domain.dx, scene.domain.r_cut * scene.domain.dx


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", default="docs/data/scaling-counts.jsonl")
    ap.add_argument("--alpha", type=float, default=1.5e-6, help="network latency per message (s)")
    ap.add_argument("--beta", type=float, default=1.0e10, help="network bandwidth per rank (bytes/s)")
    ap.add_argument("--overhead", default="docs/data/mpi-overhead.json",
                    help="scripts/performance/mpi_overhead.py --json output: sigma (without --sigma)")
    ap.add_argument("--sigma", type=float, default=None,
                    help="software cost per MPI call (s; default: measured from the 2-rank counts)")
    ap.add_argument("--weak-n", type=int, default=50, help="particles per side per rank, weak scaling")
    ap.add_argument("--png", default=None)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    rows = read_counts(args.counts)
    thr = measured()
    out = {"alpha": args.alpha, "beta": args.beta, "throughput_source": thr.get("source", "")}
    curves = {}
    for wl in ("oldroyd-b-box", "sphere-suspension"):
        cal = calibrate(rows, wl)
        sigma = args.sigma if args.sigma is not None else measured_sigma(args.overhead)
        t_pp = 1.0 / thr["particle_steps_per_s_per_core"][wl]
        t_pair = (t_pp - cal["t_row"] * cal["rows_per_owned_1"]) / cal["pairs_per_particle_1"]
        n1 = 125  # the bench box: 125^3 = 1.95M particles, the paper's D size, in the unit box
        dx = 1.0 / n1
        strong = [step_time(cal, t_pair, [1, 1, 1], (True,) * 3, dx, 4 * dx, P, args.alpha, args.beta, sigma)
                  for P in PS]
        t1 = strong[0]["step_s"]
        for r in strong:
            r["efficiency"] = t1 / (r["P"] * r["step_s"])
        weak = []
        for P in PS:
            dims = auto_dims(P, np.ones(3), 1e-9)
            length = [d * 1.0 for d in dims]  # a unit box of weak_n^3 particles per rank
            r = step_time(cal, t_pair, length, (True,) * 3, 1.0 / args.weak_n, 4.0 / args.weak_n, P,
                          args.alpha, args.beta, sigma)
            weak.append(r)
        for r in weak:
            r["efficiency"] = weak[0]["step_s"] / r["step_s"]
        out[wl] = {"calibration": cal, "sigma": sigma, "t_pair": t_pair, "strong": strong, "weak": weak}
        curves[wl] = (strong, weak)
    bench = []
    for b in BENCHMARKS:
        sc = load_scene(f"{b}-paper")
        pl = plan(sc, 1, 1)
        wl = "sphere-suspension" if sc.spheres else "oldroyd-b-box"  # the two calibrated workloads
        cal, sigma = out[wl]["calibration"], out[wl]["sigma"]
        length, periodic, dx, w = box_of(sc)
        one = step_time(cal, 1.0, length, periodic, dx, w, 1, args.alpha, args.beta, sigma)
        t_pair = pl["predicted_wall_s"] / pl["steps"] / one["compute_s"]  # plan's 1-core step as the anchor
        row = {"benchmark": b, "particles": pl["n_particles"], "steps": pl["steps"],
               "kinds": particle_kinds(sc)}
        for P in (42, 512):
            r = step_time(cal, t_pair, length, periodic, dx, w, P, args.alpha, args.beta, sigma)
            row[f"hours_{P}"] = r["step_s"] * pl["steps"] / 3600
            row[f"efficiency_{P}"] = pl["predicted_wall_s"] / pl["steps"] / (P * r["step_s"])
            row[f"dims_{P}"] = r["dims"]
        bench.append(row)
    out["benchmarks"] = bench
    if args.json:
        print(json.dumps(out))
    else:
        report(out)
    if args.png:
        plot(curves, args.png)
    return 0


def report(out):
    print(f"alpha = {out['alpha']:g} s, beta = {out['beta']:g} B/s; throughput: {out['throughput_source']}\n")
    for wl in ("oldroyd-b-box", "sphere-suspension"):
        o = out[wl]
        c = o["calibration"]
        print(f"### {wl}: pairs = {c['a']:.4g} owned + {c['b']:.4g} ghosts (max rel. misfit "
              f"{c['fit_max_rel_err']:.1e}, {c['n_rows']} rank rows); {c['messages_per_stage']:.3g} messages "
              f"per remote stage and step, {c['bytes_per_ghost']:.4g} B per ghost per step, "
              f"{c['collectives']:.3g} reductions per step; t_row = {c['t_row'] * 1e9:.3g} ns, "
              f"t_pair = {o['t_pair'] * 1e9:.3g} ns, sigma = {o['sigma'] * 1e6:.3g} us\n")
        for kind in ("strong", "weak"):
            what = ("1.95M particles (125^3)" if kind == "strong" else "125,000 particles per rank")
            print(f"{kind} scaling, {what}:\n")
            print("| P | dims | owned/rank | ghosts/owned | compute ms | halo ms | reductions ms | "
                  "Alltoall ms | step ms | efficiency |")
            print("|---|---|---|---|---|---|---|---|---|---|")
            for r in o[kind]:
                print(f"| {r['P']} | {'x'.join(map(str, r['dims']))} | {r['owned']:,.0f} | "
                      f"{r['ghosts'] / r['owned']:.3g} | {1e3 * r['compute_s']:.4g} | "
                      f"{1e3 * r['halo_s']:.3g} | "
                      f"{1e3 * r['reduce_s']:.3g} | {1e3 * r['migrate_s']:.3g} | {1e3 * r['step_s']:.4g} | "
                      f"{r['efficiency']:.3f} |")
            print()
    print("Paper-size benchmarks (one case each; plan's steps):\n")
    print("| benchmark | particles | steps | 42 cores: hours (eff.) | 512 cores: hours (eff.) |")
    print("|---|---|---|---|---|")
    for r in out["benchmarks"]:
        print(f"| {r['benchmark']} | {r['particles']:,} | {r['steps']:,} | {r['hours_42']:.3g} "
              f"({r['efficiency_42']:.2f}) | {r['hours_512']:.3g} ({r['efficiency_512']:.2f}) |")


def plot(curves, png):
    from sphve.analysis.post import _pyplot

    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for wl, (strong, weak) in curves.items():
        for ax, rows, kind in ((axes[0], strong, "strong"), (axes[1], weak, "weak")):
            ax.semilogx([r["P"] for r in rows], [r["efficiency"] for r in rows], "o-", label=wl)
            ax.set_title(f"{kind} scaling (model)")
    for ax in axes:
        ax.set_xlabel("ranks P")
        ax.set_ylabel("parallel efficiency")
        ax.set_ylim(0, 1.05)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
