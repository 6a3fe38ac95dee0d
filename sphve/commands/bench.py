"""Throughput and phase breakdown of standard workloads: `sphve bench`."""

from ..run import logs, smoke
from ..run.launch import LAUNCHER_HELP
from ._common import fail, int_list, number

NAME = "bench"
HELP = "throughput and phase breakdown of standard workloads"


def add_arguments(p):
    """The options of `sphve bench`."""
    p.add_argument("--n", type=int, default=50,
                   help="particles per side of the periodic box (default 50, i.e. 125,000 particles)")
    p.add_argument("--steps", type=number(1), default=5,
                   help="timed steps after the warm-up step (default 5)")
    p.add_argument("--layouts", type=int_list(1, "1x1,2x1", parts=2),
                   help="ranks x threads list for every workload (default: 1x1,2x1,1x2 for oldroyd-b-box, "
                   "1x1 for the others)")
    p.add_argument("--ranks", type=int_list(1, "1,2"),
                   help="rank counts at 1 thread each, e.g. 1,2 (shorthand for --layouts 1x1,2x1)")
    p.add_argument("--repeat", type=number(1), default=1,
                   help="run every layout this many times, alternating, and report the median (default 1)")
    p.add_argument("--workloads", help="comma-separated workloads (default: all)")
    p.add_argument("--json", action="store_true", help="one JSON object per workload and layout")
    p.add_argument("--no-start-up", action="store_true",
                   help="skip the cold/warm start-up measurement of a 1,000-particle run")
    p.add_argument("--launcher", default=None, help=LAUNCHER_HELP)
    p.add_argument("--update-throughput", action="store_true",
                   help="measure every workload on 1 rank (--n, --repeat rounds; default 3) and 1x1/2x1, and "
                   "write sphve/data/throughput.json, which `sphve plan` reads")
    p.add_argument("--raw", metavar="FILE", help="with --update-throughput: keep every bench run's JSON line")


def run(args, comm):
    """Benchmark standard workloads on several layouts (each in its own mpiexec)."""
    if args.update_throughput:
        import subprocess

        from ..run.throughput import TARGET, update

        try:
            data = update(args.n, args.repeat if args.repeat > 1 else 3, args.raw)
        except (ValueError, subprocess.CalledProcessError) as exc:
            fail(comm, f"--update-throughput: {exc}", code=1)
        logs.get().info(logs.json_line(data) if args.json else f"wrote {TARGET}: {data['source']}")
        return 0
    from ..run.bench import WORKLOADS, check_size, launch
    from ..run.launch import LaunchError, check_template

    workloads = args.workloads.split(",") if args.workloads else list(WORKLOADS)
    if smoke.active():  # the shortened form: the smallest box every workload builds, one timed step
        args.n, args.steps, args.repeat, args.no_start_up = min(args.n, 21), 1, 1, True
        logs.get().info(f"smoke run ({smoke.ENV_STEPS}): --n {args.n} --steps 1 --repeat 1, no start-up "
                        "measurement; the figures mean nothing")
    for w in workloads:
        if w not in WORKLOADS:
            fail(comm, f"unknown bench workload {w!r}; workloads: {', '.join(WORKLOADS)}")
        try:
            check_size(w, args.n)
        except ValueError as exc:
            fail(comm, str(exc))
    layouts = None
    if args.ranks and args.layouts:
        fail(comm, "give --ranks or --layouts, not both")
    if args.ranks:
        layouts = [(r, 1) for r in args.ranks]
    if args.layouts:
        layouts = args.layouts
    try:
        check_template(args.launcher)
        launch(layouts, workloads, args.n, args.steps, args.json, args.repeat, args.launcher)
    except (LaunchError, ValueError) as exc:
        fail(comm, str(exc), code=1)
    if not args.no_start_up:
        from ..run.bench import start_up

        start_up(args.json)
    return 0
