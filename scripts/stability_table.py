"""Markdown table of `sphve stability --json` lines (docs/stability.md).

    NUMBA_NUM_THREADS=1 .venv/bin/sphve stability --json > docs/stability.jsonl
    .venv/bin/python scripts/stability_table.py docs/stability.jsonl
"""

import json
import sys


def fmt(v, spec=".3g"):
    if v is None:
        return ""
    return format(v, spec) if isinstance(v, float) else str(v)


def main(path):
    rows = [json.loads(line) for line in open(path) if line.startswith("{")]
    print("| group | cell | outcome | steps | t | dt (start -> end) | dt set by | max density error | "
          "min eig c | reason |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        dt = f"{fmt(r.get('dt0'), '.3e')} -> {fmt(r.get('dt'), '.3e')}" if r.get("dt0") else ""
        reason = r["reason"].replace("|", "/")
        t = fmt(r.get("t"), ".4g")
        print(f"| {r['group']} | {r['cell']} | **{r['outcome']}** | {r['steps']} | {t} | {dt} | "
              f"{r.get('binding', '')} | {fmt(r.get('max_density_error'))} | {fmt(r.get('min_eig_c'))} | "
              f"{reason} |")


if __name__ == "__main__":
    main(sys.argv[1])
