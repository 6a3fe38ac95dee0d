"""The summary figure of docs/accuracy.md: every study's error against wall time, one panel per case, the
models (and levers) of each as lines, from the JSON lines `scripts/run_studies.sh` keeps.

    .venv/bin/python scripts/accuracy_summary.py docs/accuracy/*.jsonl --png docs/accuracy/summary.png
"""

import argparse
import json
import os


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--png", required=True)
    args = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = {}
    for path in args.files:
        for line in open(path):
            if line.startswith("{"):
                r = json.loads(line)
                label = " ".join(r["overrides"])
                cases.setdefault(r["case"], {}).setdefault(label, []).append(r)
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
        ax.set_ylabel("error")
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
