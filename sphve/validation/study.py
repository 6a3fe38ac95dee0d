"""`sphve study CASE`: one validation case at a ladder of resolutions, with its cost, for the error against
run time report (docs/accuracy.md).

Each level reports particles, steps, dt, wall time, core-seconds, the error against the case's reference
and the wall time `sphve plan`'s model predicts for it; the table goes to CSV and Markdown, the error
against wall time to a log-log plot with the observed convergence order between levels. The sound speed
is not scaled with the level: the Mach number is fixed, so the error levels off where the resolution error
falls below the errors that do not shrink with dx (compressibility O(Ma^2), the background pressure's
lattice error, the time step; the `--set fluid.c_s=...` lever shows which, docs/accuracy.md). A case
without an analytic reference (the paper's rotation at De = 1) measures its levels against the Richardson
extrapolate of the finest ones.
"""

import csv
import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass

from ..run import logs, smoke
from ..run.resources import seconds_for


def _startup(case, kind):
    def run(comm, res, overrides):
        from .cases import _startup_case

        return _startup_case(case, comm, False, overrides, kind, nz=res)
    return run


def _rotation(comm, res, overrides):
    from .sphere_cases import _rotation as rotation

    return rotation("sphere-rotation-newtonian", comm, False, overrides, res=res)


def _drag(comm, res, overrides):
    """phi = 0.125 at L/dx = res (a/dx = 0.31 res): the error of K against Zick & Homsy."""
    from .report import case_result
    from .sphere_cases import DRAG, drag_run

    t0 = time.perf_counter()
    sim, r = drag_run("periodic-array-drag", comm, 0.125, res, overrides, DRAG["t_end"])
    return case_result("periodic-array-drag", "|K / K_ZH - 1|", r["error"], None, sim, t0,
                       {"phi": 0.125, "a/dx": r["a/dx"], "reference": "Zick & Homsy (1982) K(phi)"},
                       {"signed_error": r["signed_error"]})


def _squeeze(comm, res, overrides):
    """The quick squeeze-pair geometry (8a box, from s = 1.5 a; gaps 0.5, 0.2, 0.1 a) at a/dx = res: the
    largest error of the approach speed against the exact two-sphere resistance."""
    from .shortrange_cases import _squeeze as squeeze

    return squeeze("squeeze-pair", comm, True, overrides, res=res)


#: the paper's rotation at De = 1: Omega_y / (gamma/2) at t = ROTATION_DE1_LAMBDAS relaxation times
ROTATION_DE1_LAMBDAS = 2


def _rotation_de1(comm, res, overrides):
    """A free sphere in Oldroyd-B shear at De = 1, beta = 0.385 (6a cube, walls at -+3a) at a/dx = res:
    its rotation rate at t = 2 lambda; the error is set against the Richardson extrapolate (`richardson`)."""
    from .rotation_studies import viscoelastic

    r = viscoelastic(comm, res=res, lambdas=ROTATION_DE1_LAMBDAS, overrides=overrides)
    return {**r, "value": r["omega_ratio_at_lambda"][str(ROTATION_DE1_LAMBDAS)], "error": None}


def richardson(res, values):
    """The Richardson extrapolate of a quantity known at resolutions ``res`` (levels, e.g. a/dx): from the
    three finest levels the order p and the limit f0 of f = f0 + C (1/res)^p; from two, p = 1 (the first
    order of the sphere torque, docs/validation.md). Returns (f0, p, how) where ``how`` says which."""
    h = [1.0 / r for r in res]
    f = list(values)
    if len(f) >= 3:
        (h1, h2, h3), (f1, f2, f3) = h[-3:], f[-3:]
        ratio = (f1 - f2) / (f2 - f3) if f2 != f3 else math.inf

        def g(p):
            return (h1 ** p - h2 ** p) / (h2 ** p - h3 ** p) - ratio

        lo, hi = 0.05, 10.0
        if math.isfinite(ratio) and ratio > 0 and g(lo) * g(hi) < 0:
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if g(lo) * g(mid) > 0 else (lo, mid)
            p = 0.5 * (lo + hi)
            how = "order fitted to the three finest levels"
        else:
            p = 1.0
            how = "the three finest levels do not converge monotonically: order 1 assumed"
    else:
        p = 1.0
        how = "two levels: order 1 assumed"
    (ha, hb), (fa, fb) = h[-2:], f[-2:]
    f0 = fb + (fb - fa) * hb ** p / (ha ** p - hb ** p)
    return f0, p, how


def _against_extrapolate(rows):
    """Set each level's error to |f / f0 - 1| against the Richardson extrapolate f0 of the levels."""
    values = [r.get("value", math.nan) for r in rows]  # no value in a smoke run's rows (SPHVE_SMOKE)
    f0, p, how = richardson([r["res"] for r in rows], values)
    for r, v in zip(rows, values, strict=True):
        r["error"] = abs(v / f0 - 1.0)
        r["reference"] = {"richardson_extrapolate": f0, "order": p, "how": how}
    return rows


@dataclass(frozen=True)
class Study:
    """One case's ladder: the resolution's name, its default levels, the runner ``(comm, res, overrides) ->
    result`` and, where the reference comes from the levels themselves, a ``finish(rows)`` that sets their
    errors."""

    res_name: str
    levels: tuple
    runner: Callable
    finish: Callable | None = None


STUDIES = {
    "couette-startup": Study("L/dx", (10, 20, 40, 80), _startup("couette-startup", "couette")),
    "poiseuille-startup": Study("L/dx", (10, 20, 40, 80), _startup("poiseuille-startup", "pois")),
    "sphere-rotation-newtonian": Study("a/dx", (3, 4, 5, 6), _rotation),
    "periodic-array-drag": Study("L/dx", (16, 24, 32), _drag),
    "squeeze-pair": Study("a/dx", (3, 4, 5), _squeeze),
    "sphere-rotation-de1": Study("a/dx", (3, 4, 5), _rotation_de1, _against_extrapolate),
}


def _order(prev, row):
    if prev["error"] > 0 and row["error"] > 0:
        return math.log(prev["error"] / row["error"]) / math.log(row["res"] / prev["res"])
    return None


def run_study(case, comm, levels=None, overrides=(), report=None, dt_factor=None):
    """Run ``case`` at each level; returns the rows (the same on every rank). ``dt_factor`` f scales every
    limit of the automatic dt (`timestep.factor_overrides`; None: the scene's own factors)."""
    from ..core.timestep import factor_overrides

    st = STUDIES[case]
    if dt_factor is not None:
        overrides = [*overrides, *factor_overrides(dt_factor)]
    rows = []
    levels = list(levels or st.levels)
    if smoke.active() and len(levels) > 2:  # the shortened form: the two coarsest levels make a study
        levels = levels[:2]
    for res in levels:
        t0 = time.perf_counter()
        try:
            r = st.runner(comm, res, list(overrides))
        except smoke.SmokeStop as exc:  # the shortened form (SPHVE_SMOKE): it ran, nothing measured
            r = smoke.result(exc, t0, case=case)
        row = {"case": case, "res": res, "res_name": st.res_name, "overrides": list(overrides),
               "dt_factor": dt_factor,
               "n_particles": r["n_particles"], "steps": r["steps"], "dt": r["dt"], "wall_s": r["wall_s"],
               "core_s": r["wall_s"] * r["ranks"], "ranks": r["ranks"], "error": r["error"],
               "n_of_kinds": r["n_of_kinds"], "polymer": r["polymer"],
               "predicted_wall_s": seconds_for(r["n_of_kinds"], r["steps"], r["ranks"], 1, r["polymer"])}
        # the quantity, its sign, the squeeze's per-gap errors, "smoke" for a smoke run
        for key in ("value", "signed_error", "gaps", "result", "dt_start", "dt_limit"):
            if key in r:
                row[key] = r[key]
        rows.append(row)
        if st.finish is not None:  # the errors come from all the levels: say where it stands meanwhile
            value = r.get("value", math.nan)  # none in a smoke run's row
            logs.get().info(f"{case} [{row_settings(row)}] {st.res_name} = {res}: {value:.6g} after "
                            f"{r['wall_s']:.1f} s ({r['n_particles']} particles, {r['steps']} steps)")
        else:
            if len(rows) > 1:
                row["order"] = _order(rows[-2], row)
            if report:
                report(row)
    if st.finish is not None:
        st.finish(rows)
        for k, row in enumerate(rows):
            if k:
                row["order"] = _order(rows[k - 1], row)
            if report:
                report(row)
    return rows


def row_settings(row, with_factor=True):
    """A row's overrides as one string, its dt factor's four keys as "dt x f" (or left out)."""
    from ..core.timestep import factor_overrides

    f = row.get("dt_factor")
    keys = set(factor_overrides(f)) if f is not None else set()
    parts = [o for o in row["overrides"] if o not in keys]
    if f is not None and with_factor:
        parts.append(f"dt x {f:g}")
    return " ".join(parts)


def write_tables(rows, out_dir, stem):
    """CSV and Markdown tables of a study's rows; returns their paths."""
    os.makedirs(out_dir, exist_ok=True)
    keys = ["case", "res", "res_name", "overrides", "dt_factor", "n_particles", "steps", "dt", "dt_limit",
            "wall_s", "core_s", "ranks", "error", "order", "predicted_wall_s"]
    csv_path = os.path.join(out_dir, stem + ".csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(keys)
        for r in rows:
            w.writerow([json.dumps(r.get(k)) if k == "overrides" else r.get(k, "") for k in keys])
    md_path = os.path.join(out_dir, stem + ".md")
    with open(md_path, "w") as f:
        f.write("| case | settings | dt factor | level | particles | steps | dt | wall s | core-s | "
                "predicted s | error | order |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            order = "" if r.get("order") is None else f"{r['order']:.2f}"
            f_dt = r.get("dt_factor")
            settings = row_settings(r, with_factor=False) or "default"
            f.write(f"| {r['case']} | {settings} | {'scene' if f_dt is None else f'{f_dt:g}'} | "
                    f"{r['res_name']} = {r['res']} | {r['n_particles']} | "
                    f"{r['steps']} | {r['dt']:.3e} | {r['wall_s']:.1f} | {r['core_s']:.1f} | "
                    f"{r['predicted_wall_s']:.1f} | {r['error']:.3%} | {order} |\n")
    return csv_path, md_path


def ylabel(case):
    """The error axis of a case's plot: what its reference is."""
    if STUDIES[case].finish is not None:
        return "error against each model's Richardson extrapolate"
    return "error against the reference"


def plot(series, png, title):
    """Log-log error against wall time, one line per (label, rows) series, each level annotated."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for label, rows in series:
        x = [r["wall_s"] for r in rows]
        y = [r["error"] for r in rows]
        ax.loglog(x, y, "o-", label=label)
        for r in rows:
            order = "" if r.get("order") is None else f" (p={r['order']:.2f})"
            note = f"{r['res']}{order}"
            ax.annotate(note, (r["wall_s"], r["error"]), textcoords="offset points", xytext=(4, 4),
                        fontsize=7)
    ax.set_xlabel("wall time on the study's ranks [s]")
    ax.set_ylabel(ylabel(series[0][1][0]["case"]))
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png
