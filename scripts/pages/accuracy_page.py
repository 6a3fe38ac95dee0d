"""Write the tables of docs/accuracy.md from the studies' JSON lines (docs/accuracy/*.jsonl): one table per
case (both models, every lever) and the check of `sphve plan`'s time model against the measured times.

    .venv/bin/python scripts/pages/accuracy_page.py docs/accuracy/*.jsonl > docs/accuracy/tables.md

The plan's prediction of each level is computed here from its particle counts and steps with the present
time model and throughput file (sphve/data/throughput.json), the one `sphve plan` uses now.
"""

import json
import math
import sys

from sphve.run.resources import measured, seconds_for
from sphve.validation.study import row_settings


def main(paths):
    rows = [json.loads(line) for p in paths for line in open(p) if line.startswith("{")]
    for r in rows:
        r["predicted_wall_s"] = seconds_for(r["n_of_kinds"], r["steps"], r["ranks"], 1, r["polymer"])
        for key in ("error", "value", "wall_s"):  # null in a smoke run's rows (SPHVE_SMOKE): nothing measured
            if key in r and not r[key]:
                r[key] = math.nan if r[key] is None or key == "wall_s" else r[key]
    print(f"(plan's predictions from {measured()['source']})\n")
    cases = {}
    for r in rows:
        cases.setdefault(r["case"], []).append(r)
    for case, rs in cases.items():
        valued = "value" in rs[0]  # a case measured against the extrapolate of its own levels
        print(f"### {case}\n")
        print("| settings | level | particles | steps | dt | wall s (2 ranks) | core-s | plan's prediction | "
              + ("value | " if valued else "") + "error | order |")
        print("|---|---|---|---|---|---|---|---|---|---|" + ("---|" if valued else ""))
        for r in rs:
            order = "" if r.get("order") is None else f"{r['order']:.2f}"
            value = f"{r.get('value', math.nan):.4f} | " if valued else ""
            print(f"| {row_settings(r)} | {r['res_name']} = {r['res']} | {r['n_particles']} | "
                  f"{r['steps']} | {r['dt']:.3e} | {r['wall_s']:.1f} | {r['core_s']:.1f} | "
                  f"{r['predicted_wall_s']:.1f} s ({r['predicted_wall_s'] / r['wall_s'] - 1:+.0%}) | "
                  f"{value}{r['error']:.3%} | {order} |")
        if valued:
            refs = {row_settings(r): r["reference"] for r in rs}
            print("\nThe reference of each settings: " + "; ".join(
                f"{k}: {v['richardson_extrapolate']:.4f} (order {v['order']:.2f}, {v['how']})"
                for k, v in refs.items()) + ".")
        print()
    dev = [r["predicted_wall_s"] / r["wall_s"] - 1 for r in rows]
    within = sum(abs(d) <= 0.3 for d in dev)
    print(f"The plan's time model against the {len(rows)} measured levels: {within} within 30%, the "
          f"largest deviations {min(dev):+.0%} and {max(dev):+.0%}.")


if __name__ == "__main__":
    main(sys.argv[1:])
