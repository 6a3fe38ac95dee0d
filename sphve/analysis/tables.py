"""Markdown tables of the JSON lines `sphve validate --json` and `sphve stability --json` write (the tables
of README.md, docs/validation.md and docs/stability.md): `sphve validate --table FILE`, `sphve stability
--table FILE`."""

import json


def read_rows(path):
    """The JSON objects of a file of JSON lines (other lines, such as log lines, are skipped)."""
    with open(path) as f:
        return [json.loads(line) for line in f if line.startswith("{")]


def _percent(x, fmt=".2%"):
    """A percentage, or for the round-off-sized numbers of the conservation checks a plain exponent."""
    return f"{x:.1e}" if 0 < abs(x) < 1e-4 else format(x, fmt)


def validation_table(rows):
    """One Markdown row per validation result (a smoke row, a report-only study, a verdict)."""
    out = ["| case | quantity | error | tolerance | result | particles | ranks | steps | wall s "
           "| parameters |", "|---|---|---|---|---|---|---|---|---|---|"]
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
        elif r.get("guard"):  # stopped by a guard of `sphve run`
            err, tol, result = "-", "-", f"FAIL (guard {r['guard']})"
        else:
            err, tol = _percent(r["error"]), _percent(r["tolerance"], ".1%").replace(".0%", "%")  # 1%, 0.5%
            result = "pass" if r["passed"] else "FAIL"
        out.append(f"| {r['case']} | {quantity} | {err} | {tol} | {result} | {r['n_particles']} "
                   f"| {r['ranks']} | {r['steps']} | {r['wall_s']:.0f} | {par} |")
    return out


def _fmt(v, spec=".3g"):
    if v is None:
        return ""
    return format(v, spec) if isinstance(v, float) else str(v)


def stability_table(rows):
    """One Markdown row per cell of the stability matrix."""
    out = ["| group | cell | outcome | steps | t | dt (start -> end) | dt set by | max density error | "
           "min eig c | reason |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        dt = f"{_fmt(r.get('dt0'), '.3e')} -> {_fmt(r.get('dt'), '.3e')}" if r.get("dt0") else ""
        reason = r["reason"].replace("|", "/")
        t = _fmt(r.get("t"), ".4g")
        out.append(f"| {r['group']} | {r['cell']} | **{r['outcome']}** | {r['steps']} | {t} "
                   f"| {dt} | {r.get('binding', '')} | {_fmt(r.get('max_density_error'))} | "
                   f"{_fmt(r.get('min_eig_c'))} | {reason} |")
    return out
