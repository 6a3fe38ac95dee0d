"""A validation case at a ladder of resolutions, error against run time: `sphve study`."""

import os
import sys

from ..run import logs
from ..run.launch import LAUNCHER_HELP
from ._common import fail, float_list, int_list, number, without_launch_options

NAME = "study"
HELP = "a validation case at a ladder of resolutions: error against run time"


def add_arguments(p):
    """The options of `sphve study`."""
    p.add_argument("case", help="couette-startup, poiseuille-startup, sphere-rotation-newtonian, "
                    "periodic-array-drag, squeeze-pair, sphere-rotation-de1")
    p.add_argument("--res", type=int_list(2, "10,20,40"),
                   help="comma-separated resolution levels (default: the case's ladder)")
    p.add_argument("--models", default="sphve",
                    help="comma-separated models, e.g. sphve,paper (default sphve)")
    p.add_argument("--dt-factors", type=float_list("1,1.5,2,3"),
                   help="comma-separated factors on every limit of the automatic dt (dt = f x the binding "
                        "limit): each factor is a series of its own (default: the scene's, 1 series)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a scene key at every level")
    p.add_argument("--ranks", type=number(1), help="launch the study on N ranks (see --launcher)")
    p.add_argument("--launcher", default=None, help=LAUNCHER_HELP)
    p.add_argument("--out", help="folder for the CSV and Markdown tables and the plot")
    p.add_argument("--tag", help="suffix of the output names (e.g. the lever being varied)")
    p.add_argument("--json", action="store_true", help="one JSON object per level and line")


def run(args, comm):
    """A validation case at a ladder of resolutions: error against run time, for each model asked."""
    from ..validation.study import STUDIES, plot, row_settings, run_study, write_tables

    if args.case not in STUDIES:
        fail(comm, f"unknown study case {args.case!r}; cases: {', '.join(STUDIES)}")
    if args.ranks is not None and args.ranks != comm.Get_size():
        if comm.Get_size() > 1:
            fail(comm, f"--ranks {args.ranks}: already running on {comm.Get_size()} ranks; launch once")
        from ..run.launch import LaunchError, python_job
        from ..run.launch import run as run_job

        try:
            cmd, env = python_job(args.ranks, ["-m", "sphve.cli", *without_launch_options(sys.argv[1:])],
                                  template=args.launcher)
            run_job(cmd, env)
        except (LaunchError, ValueError) as exc:
            fail(comm, str(exc), code=1)
        return 0
    levels = args.res
    if levels and len(levels) < 2:
        fail(comm, f"--res {','.join(map(str, levels))}: at least two levels")
    models = args.models.split(",")
    for m in models:
        from ..scene.schema import MODELS

        if m not in MODELS:
            fail(comm, f"--models {args.models!r}: {m!r} is not one of {', '.join(MODELS)}")

    def report(row):
        if args.json:
            logs.get().info(logs.json_line(row))
        else:
            order = "" if row.get("order") is None else f", order {row['order']:.2f}"
            head = f"{row['case']} [{row_settings(row)}] {row['res_name']} = {row['res']}"
            logs.get().info(f"{head}: {row['n_particles']} particles, {row['steps']} steps, wall "
                            f"{row['wall_s']:.1f} s (predicted {row['predicted_wall_s']:.1f} s), "
                            + ("smoke run (SPHVE_SMOKE), nothing measured" if row.get("result") == "smoke"
                               else f"error {row['error']:.4%}{order}"))

    series = []
    for m in models:
        for f in args.dt_factors or [None]:
            rows = run_study(args.case, comm, levels, [f"model={m}", *(args.set or [])], report, dt_factor=f)
            label = f"model = {m!r}" + (f", {' '.join(args.set)}" if args.set else "")
            series.append((label + (f", dt x {f:g}" if f is not None else ""), rows))
    if comm.Get_rank() == 0 and args.out:
        stem = f"study-{args.case}" + (f"-{args.tag}" if args.tag else "")
        paths = write_tables([r for _, rows in series for r in rows], args.out, stem)
        png = plot(series, os.path.join(args.out, stem + ".png"),
                   f"{args.case}: error against wall time on {comm.Get_size()} rank(s)")
        logs.get().info(f"wrote {paths[0]}, {paths[1]}, {png}")
    return 0
