"""`sphve study CASE`: one validation case at a ladder of resolutions, with its cost, for the error against
run time report (docs/accuracy.md).

Each level reports particles, steps, dt, wall time, core-seconds, the error against the case's reference
and the wall time `sphve plan`'s model predicts for it; the table goes to CSV and Markdown, the error
against wall time to a log-log plot with the observed convergence order between levels. The sound speed
is not scaled with the level: the Mach number is fixed, so the error levels off at the compressibility
error O(Ma^2) once the resolution error is below it (the `--set fluid.c_s=...` lever shows it).
"""

import csv
import json
import math
import os
import time

from .resources import seconds_for


def _startup(case, kind):
    def run(comm, res, overrides):
        from .validation.cases import _startup_case

        return _startup_case(case, comm, False, overrides, kind, nz=res)
    return run


def _rotation(comm, res, overrides):
    from .validation.sphere_cases import _rotation as rotation

    return rotation("sphere-rotation-newtonian", comm, False, overrides, res=res)


def _drag(comm, res, overrides):
    """phi = 0.125 at L/dx = res (a/dx = 0.31 res): the error of K against Zick & Homsy."""
    from .validation.report import case_result
    from .validation.sphere_cases import DRAG, drag_run

    t0 = time.perf_counter()
    sim, r = drag_run("periodic-array-drag", comm, 0.125, res, overrides, DRAG["t_end"])
    return case_result("periodic-array-drag", "|K / K_ZH - 1|", r["error"], None, sim, t0,
                       {"phi": 0.125, "a/dx": r["a/dx"], "reference": "Zick & Homsy (1982) K(phi)"},
                       {"signed_error": r["signed_error"]})


#: case -> (the resolution's name, default levels, workload of the time model, runner(comm, res, overrides))
STUDIES = {
    "couette-startup": ("L/dx", (10, 20, 40, 80), "couette-cell", _startup("couette-startup", "couette")),
    "poiseuille-startup": ("L/dx", (10, 20, 40, 80), "couette-cell", _startup("poiseuille-startup", "pois")),
    "sphere-rotation-newtonian": ("a/dx", (3, 4, 5, 6), "sphere-suspension", _rotation),
    "periodic-array-drag": ("L/dx", (16, 24, 32), "sphere-suspension", _drag),
}


def run_study(case, comm, levels=None, overrides=(), report=None):
    """Run ``case`` at each level; returns the rows (the same on every rank)."""
    label, default, workload, runner = STUDIES[case]
    rows = []
    for res in levels or default:
        r = runner(comm, res, list(overrides))
        row = {"case": case, "res": res, "res_name": label, "overrides": list(overrides),
               "n_particles": r["n_particles"], "steps": r["steps"], "dt": r["dt"], "wall_s": r["wall_s"],
               "core_s": r["wall_s"] * r["ranks"], "ranks": r["ranks"], "error": r["error"],
               "predicted_wall_s": seconds_for(r["n_particles"], r["steps"], r["ranks"], 1, workload)}
        if rows:
            prev = rows[-1]
            row["order"] = (math.log(prev["error"] / row["error"]) / math.log(res / prev["res"])
                            if prev["error"] > 0 and row["error"] > 0 else None)
        rows.append(row)
        if report:
            report(row)
    return rows


def write_tables(rows, out_dir, stem):
    """CSV and Markdown tables of a study's rows; returns their paths."""
    os.makedirs(out_dir, exist_ok=True)
    keys = ["case", "res", "res_name", "overrides", "n_particles", "steps", "dt", "wall_s", "core_s", "ranks",
            "error", "order", "predicted_wall_s"]
    csv_path = os.path.join(out_dir, stem + ".csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(keys)
        for r in rows:
            w.writerow([json.dumps(r.get(k)) if k == "overrides" else r.get(k, "") for k in keys])
    md_path = os.path.join(out_dir, stem + ".md")
    with open(md_path, "w") as f:
        f.write("| case | settings | level | particles | steps | dt | wall s | core-s | predicted s | "
                "error | order |\n|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            order = "" if r.get("order") is None else f"{r['order']:.2f}"
            settings = " ".join(r["overrides"]) or "default"
            f.write(f"| {r['case']} | {settings} | {r['res_name']} = {r['res']} | {r['n_particles']} | "
                    f"{r['steps']} | {r['dt']:.3e} | {r['wall_s']:.1f} | {r['core_s']:.1f} | "
                    f"{r['predicted_wall_s']:.1f} | {r['error']:.3%} | {order} |\n")
    return csv_path, md_path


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
    ax.set_ylabel("error against the reference")
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png
