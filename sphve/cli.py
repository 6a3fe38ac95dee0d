"""Command line: `sphve run | scenes | info | validate`. Runs unchanged under `mpiexec -n N`."""

import argparse
import json
import os
import sys

from . import logs


def _comm():
    from mpi4py import MPI

    return MPI.COMM_WORLD


def _fail(comm, msg, code=2):
    """Report a user error on rank 0 as one line and exit with `code` on every rank."""
    logs.configure(comm).error(f"sphve: error: {msg}")
    sys.exit(code)


def cmd_run(args, comm):
    """Run a scene file or built-in."""
    from .runner import run_scene
    from .scene import load_scene

    overrides = list(args.set or [])
    if args.t_end is not None:
        overrides.append(f"time.t_end={args.t_end}")
    scene = load_scene(args.scene, overrides)
    run_scene(scene, comm, out_dir=args.out, max_steps=args.max_steps)
    return 0


def cmd_scenes(args, comm):
    """List the built-in scenes, one line each."""
    from .scene import builtin_scenes

    scenes = builtin_scenes()
    width = max(len(n) for n in scenes)
    for name, desc in sorted(scenes.items()):
        logs.get().info(f"{name:<{width}}  {desc}")
    return 0


def cmd_info(args, comm):
    """Print versions, MPI vendor and size, parallel-HDF5 support and numba threads."""
    import h5py
    import mpi4py
    import numba
    import numpy
    from mpi4py import MPI

    from . import __version__

    lib = MPI.Get_library_version().replace("\x00", "").splitlines()[0]
    log = logs.get()
    log.info(f"sphve {__version__}")
    log.info(f"python {sys.version.split()[0]}, numpy {numpy.__version__}, numba {numba.__version__}, "
             f"mpi4py {mpi4py.__version__}, h5py {h5py.__version__} (HDF5 {h5py.version.hdf5_version})")
    log.info(f"MPI: {lib}; vendor {MPI.get_vendor()}; size {comm.Get_size()}")
    log.info(f"h5py MPI (parallel HDF5): {bool(h5py.get_config().mpi)}")
    log.info(f"numba threads: {numba.get_num_threads()} (layer {numba.config.THREADING_LAYER}, "
             f"NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'unset')})")
    return 0


def cmd_validate(args, comm):
    """Run validation cases; exit 0 iff all passed."""
    from .validation.cases import CASES, run_case

    names = args.cases or list(CASES)
    unknown = [n for n in names if n not in CASES]
    if unknown:
        _fail(comm, f"unknown validation case {unknown[0]!r}; cases: {', '.join(CASES)}")
    ok = True
    for name in names:
        res = run_case(name, comm, quick=args.quick, overrides=args.set or ())
        ok &= bool(res["passed"])
        if args.json:
            logs.get().info(json.dumps(res))
        else:
            tol = "report only" if res["tolerance"] is None else f"tolerance {res['tolerance']:.1%}"
            logs.get().info(f"{res['case']}: {res['quantity']} error {res['error']:.3%} ({tol}) -> "
                            f"{'PASS' if res['passed'] else 'FAIL'}  [{res['n_particles']} particles, "
                            f"{res['ranks']} ranks, {res['steps']} steps, {res['wall_s']:.1f} s]"
                            + (f" with {' '.join(args.set)}" if args.set else ""))
    return 0 if ok else 1


def cmd_profile(args, comm):
    """Plot the channel velocity profile of an output file against the analytic solution."""
    from .post import profile_plot

    if comm.Get_rank() == 0:  # a serial post-processing step: rank 0 reads and plots
        worst = profile_plot(args.file, args.png)
        logs.get().info(f"wrote {args.png}; max |u - u_exact| over the plotted snapshots = {worst:.4g}")
    return 0


def cmd_bench(args, comm):
    """Benchmark standard workloads on several layouts (each in its own mpiexec)."""
    from .bench import WORKLOADS, check_size, launch

    workloads = args.workloads.split(",") if args.workloads else list(WORKLOADS)
    for w in workloads:
        if w not in WORKLOADS:
            _fail(comm, f"unknown bench workload {w!r}; workloads: {', '.join(WORKLOADS)}")
        try:
            check_size(w, args.n)
        except ValueError as exc:
            _fail(comm, str(exc))
    layouts = None
    if args.ranks and args.layouts:
        _fail(comm, "give --ranks or --layouts, not both")
    if args.repeat < 1:
        _fail(comm, f"--repeat {args.repeat}: must be >= 1")
    if args.ranks:
        try:
            layouts = [(int(r), 1) for r in args.ranks.split(",")]
        except ValueError:
            _fail(comm, f"--ranks {args.ranks!r}: expected a comma-separated list of rank counts, e.g. 1,2")
        if any(r < 1 for r, _ in layouts):
            _fail(comm, f"--ranks {args.ranks!r}: rank counts must be >= 1")
    if args.layouts:
        try:
            layouts = [tuple(int(v) for v in lay.split("x")) for lay in args.layouts.split(",")]
        except ValueError:
            _fail(comm, f"--layouts {args.layouts!r}: expected RANKSxTHREADS,... e.g. 1x1,2x1")
        if any(len(lay) != 2 or min(lay) < 1 for lay in layouts):
            _fail(comm, f"--layouts {args.layouts!r}: expected RANKSxTHREADS,... with both >= 1")
    launch(layouts, workloads, args.n, args.steps, args.json, args.repeat)
    if not args.no_start_up:
        from .bench import start_up

        start_up(args.json)
    return 0


def build_parser():
    """The argparse tree of all sub-commands."""
    ap = argparse.ArgumentParser(prog="sphve", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a scene (TOML file or built-in name)")
    r.add_argument("scene")
    r.add_argument("--out", default=".", help="output directory (default: .)")
    r.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scene key, e.g. fluid.beta=0.5")
    r.add_argument("--t-end", type=float, help="override time.t_end")
    r.add_argument("--max-steps", type=int, help="stop after this many steps")
    r.set_defaults(func=cmd_run)
    s = sub.add_parser("scenes", help="list built-in scenes")
    s.set_defaults(func=cmd_scenes)
    i = sub.add_parser("info", help="versions, MPI, parallel HDF5, numba threads")
    i.set_defaults(func=cmd_info)
    v = sub.add_parser("validate", help="run analytic validation cases")
    v.add_argument("cases", nargs="*", help="case names (default: all)")
    v.add_argument("--quick", action="store_true", help="short, coarse forms (as in the test suite)")
    v.add_argument("--json", action="store_true", help="one JSON object per case and line")
    v.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scene key in every case (sensitivity studies), e.g. walls.ratio_cap=1e9")
    v.set_defaults(func=cmd_validate)
    b = sub.add_parser("bench", help="throughput and phase breakdown of standard workloads")
    b.add_argument("--n", type=int, default=50,
                   help="particles per side of the periodic box (default 50, i.e. 125,000 particles)")
    b.add_argument("--steps", type=int, default=5, help="timed steps after the warm-up step (default 5)")
    b.add_argument("--layouts", help="ranks x threads list for every workload (default: 1x1,2x1,1x2 for "
                   "oldroyd-b-box, 1x1 for the others)")
    b.add_argument("--ranks", help="rank counts at 1 thread each, e.g. 1,2 (shorthand for --layouts 1x1,2x1)")
    b.add_argument("--repeat", type=int, default=1,
                   help="run every layout this many times, alternating, and report the median (default 1)")
    b.add_argument("--workloads", help="comma-separated workloads (default: all)")
    b.add_argument("--json", action="store_true", help="one JSON object per workload and layout")
    b.add_argument("--no-start-up", action="store_true",
                   help="skip the cold/warm start-up measurement of a 1,000-particle run")
    b.set_defaults(func=cmd_bench)
    pr = sub.add_parser("profile", help="plot u_x(z) of a channel run against the analytic solution")
    pr.add_argument("file", help="H5MD file written by `sphve run`")
    pr.add_argument("--png", default="profile.png", help="output image (default: profile.png)")
    pr.set_defaults(func=cmd_profile)
    return ap


def main(argv=None):
    """Entry point of the `sphve` script."""
    args = build_parser().parse_args(argv)
    comm = _comm()
    logs.configure(comm)
    from decomposition import DecompositionError

    from .scene import SceneError
    from .timestep import TimeStepError

    try:
        return args.func(args, comm)
    except (SceneError, TimeStepError, DecompositionError) as exc:
        _fail(comm, str(exc))


if __name__ == "__main__":
    sys.exit(main())
