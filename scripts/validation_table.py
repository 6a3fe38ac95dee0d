"""Markdown table from `sphve validate --json` output lines (stdin or a file): used for the README."""

import json
import sys


def main(path=None):
    """Print one table row per case."""
    src = open(path) if path else sys.stdin
    rows = [json.loads(ln) for ln in src if ln.startswith("{")]
    print("| case | quantity | error | tolerance | result | particles | ranks | steps | wall s "
          "| parameters |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        p = r["parameters"]
        keys = [k for k in ("beta", "E", "Wi", "Re", "Ma", "resolution") if k in p]
        par = ", ".join(f"{k}={p[k]:.3g}" if isinstance(p[k], float) else f"{k}: {p[k]}" for k in keys)
        quantity = r["quantity"].replace("|", "\\|")  # a literal | would end the markdown cell
        print(f"| {r['case']} | {quantity} | {r['error']:.2%} | {r['tolerance']:.0%} | "
              f"{'pass' if r['passed'] else 'FAIL'} | {r['n_particles']} | {r['ranks']} | {r['steps']} | "
              f"{r['wall_s']:.0f} | {par} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
