"""The figures of docs/accuracy.md from the JSON lines `scripts/run_studies.sh` keeps: the summary, every
study's error against wall time, one panel per case, the models (and levers) of each as lines; with
--cases DIR also each study's own plot (DIR/STEM.png for STEM.jsonl, as `sphve study --out` draws it).

    .venv/bin/python scripts/pages/accuracy_summary.py docs/accuracy/*.jsonl --png docs/accuracy/summary.png \
        --cases docs/accuracy
"""

import argparse
import json
import math
import os


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--png", required=True)
    ap.add_argument("--cases", help="also redraw each file's own study plot into this folder")
    args = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = {}
    for path in args.files:
        per_file = {}
        for line in open(path):
            if line.startswith("{"):
                r = json.loads(line)
                if r.get("error") is None:  # a smoke run's row (SPHVE_SMOKE): nothing measured, no point
                    r["error"] = math.nan
                label = " ".join(r["overrides"])
                cases.setdefault(r["case"], {}).setdefault(label, []).append(r)
                per_file.setdefault(label, []).append(r)
        if args.cases and per_file:
            from sphve.validation.study import plot

            stem = os.path.splitext(os.path.basename(path))[0]
            case = next(iter(per_file.values()))[0]["case"]
            png = plot(list(per_file.items()), os.path.join(args.cases, stem + ".png"),
                       f"{case}: error against wall time on 2 rank(s)")
            print(f"wrote {png}")
    n = len(cases)
    cols = min(n, 2)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 4.2 * rows), squeeze=False)
    for ax, (case, series) in zip(axes.ravel(), sorted(cases.items()), strict=False):
        for label, rs in sorted(series.items()):
            rs = sorted(rs, key=lambda r: r["res"])
            ax.loglog([r["wall_s"] for r in rs], [r["error"] for r in rs], "o-", label=label)
            for r in rs:
                ax.annotate(str(r["res"]), (r["wall_s"], r["error"]), textcoords="offset points",
                            xytext=(3, 3), fontsize=7)
        ax.set_title(f"{case} ({rs[0]['res_name']} at the points)", fontsize=9)
        ax.set_xlabel("wall time on 2 ranks [s]")
        from sphve.validation.study import ylabel

        ax.set_ylabel(ylabel(case).replace("error against", "error vs"), fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    fig.tight_layout()
    os.makedirs(os.path.dirname(args.png) or ".", exist_ok=True)
    fig.savefig(args.png, dpi=110)
    print(f"wrote {args.png} ({n} cases)")


if __name__ == "__main__":
    main()
