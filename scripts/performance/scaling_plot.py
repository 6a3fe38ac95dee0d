"""Parallel efficiency from `sphve bench --json` lines (jobs/slurm/scaling-{strong,weak}.sbatch): a table and
a plot of throughput per core over the 1-rank throughput, per workload.

    .venv/bin/python scripts/performance/scaling_plot.py LINES.jsonl [...] [--png scaling.png]

Efficiency E(P) = (particle-steps/s on P ranks / P) / (particle-steps/s on 1 rank): the strong-scaling
T1 / (P T_P) when the problem is the same, and the weak-scaling T1 / T_P when it grows with P.
"""

import argparse
import json
import sys


def read(paths):
    """The bench result lines (those with s_per_step), as dicts."""
    rows = []
    for p in paths:
        with open(p) as f:
            rows += [r for r in (json.loads(x) for x in f if x.startswith("{")) if "s_per_step" in r]
    return rows


def efficiencies(rows):
    """{workload: [(cores, particles, s_per_step, efficiency), ...]} sorted by cores; needs a 1x1 row."""
    out = {}
    for wl in sorted({r["workload"] for r in rows}):
        rs = sorted((r for r in rows if r["workload"] == wl), key=lambda r: r["ranks"] * r["threads"])
        base = [r for r in rs if r["ranks"] * r["threads"] == 1]
        if not base:
            raise SystemExit(f"{wl}: no 1-rank x 1-thread line to compare with")
        b = base[-1]["particle_steps_per_s"]
        out[wl] = [(r["ranks"] * r["threads"], r["n_particles"], r["s_per_step"],
                    r["particle_steps_per_s"] / (r["ranks"] * r["threads"]) / b) for r in rs]
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("lines", nargs="+")
    ap.add_argument("--png", default=None)
    args = ap.parse_args(argv)
    eff = efficiencies(read(args.lines))
    for wl, pts in eff.items():
        print(f"{wl}:")
        for cores, n, s, e in pts:
            print(f"  {cores:6d} cores  {n:>12,d} particles  {s:.4g} s/step  efficiency {e:.3f}")
    if args.png:
        from sphve.analysis.post import _pyplot

        plt = _pyplot()
        fig, ax = plt.subplots(figsize=(5.5, 4))
        for wl, pts in eff.items():
            ax.semilogx([p[0] for p in pts], [p[3] for p in pts], "o-", label=wl)
        ax.set_xlabel("cores")
        ax.set_ylabel("efficiency (throughput per core / 1 core)")
        ax.set_ylim(0, 1.1)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(args.png, dpi=110)
        plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
