"""Markdown table from `sphve validate --json` output lines (stdin or a file): used for the README."""

import json
import sys


def _percent(x, fmt=".2%"):
    """A percentage, or for the round-off-sized numbers of the conservation checks a plain exponent."""
    return f"{x:.1e}" if 0 < abs(x) < 1e-4 else format(x, fmt)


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
        if r.get("result") == "smoke":  # SPHVE_SMOKE: the case ran a few steps and measured nothing
            err, tol, result = "-", "-", "smoke"
        elif r.get("report_only"):
            err = ", ".join(f"{lv['error']:.2%}" for lv in r["levels"])
            tol, result = "-", "report"
        else:
            err, tol = _percent(r["error"]), _percent(r["tolerance"], ".1%").replace(".0%", "%")  # 1%, 0.5%
            result = "pass" if r["passed"] else "FAIL"
        print(f"| {r['case']} | {quantity} | {err} | {tol} | "
              f"{result} | {r['n_particles']} | {r['ranks']} | {r['steps']} | "
              f"{r['wall_s']:.0f} | {par} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
