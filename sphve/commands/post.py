"""Post-processing of output files and benchmark figures: `sphve post`."""

import os

from ..run import logs
from ._common import fail

NAME = "post"
HELP = "body trajectories (CSV, plot), 2D slices of Tr(c) or |u| of output"


def add_arguments(p):
    """The options of `sphve post`."""
    p.add_argument("files", nargs="+", metavar="file",
                    help="a particle file (e.g. OUT/sphve.h5) or the per-body file (OUT/bodies.h5); with "
                    "--benchmark, the runs (folders or any file in them, or digests: docs/benchmarks.md)")
    p.add_argument("--benchmark", choices=["rotation", "migration", "pair", "sedimentation"],
                    help="the paper figure of a benchmark from several runs (Fig. 2, 3-4, 5/8, 9)")
    p.add_argument("--png", help="image of --benchmark (default: BENCH.png)")
    p.add_argument("--json", action="store_true", help="with --benchmark: one JSON object per run")
    p.add_argument("--csv", metavar="FILE", help="write the per-body rows as CSV")
    p.add_argument("--trajectory", metavar="PNG", help="plot the sphere trajectories")
    p.add_argument("--rheology", metavar="PNG", help="plot eta_r(t), N1(t), N2(t) of a Lees-Edwards run "
                    "(running and block averages)")
    p.add_argument("--trajectory-plane", default="xz", choices=["xz", "xy", "yz", "zx"],
                    help="plane of the trajectory plot (default xz: flow, gradient)")
    p.add_argument("--slice", metavar="PNG", help="plot a 2D slice of --field on --plane at --frame")
    p.add_argument("--field", default="auto", choices=["auto", "trc", "speed"],
                    help="slice field: Tr(c), the speed |u|, or auto (Tr(c) with a polymer)")
    p.add_argument("--plane", default="y", help="slice plane AXIS or AXIS=VALUE, taken to the nearest "
                    "lattice plane of the particles (default: the mid y plane)")
    p.add_argument("--frame", type=int, default=-1, help="frame index of the slice (default -1: the last)")


def run(args, comm):
    """Post-process an output file: body trajectories to CSV and a plot, a 2D slice of Tr(c) or |u|."""
    from ..analysis import post

    if comm.Get_rank() != 0:  # serial: rank 0 reads and plots
        return 0
    import h5py

    if args.benchmark:
        return _post_benchmark(args, comm)
    if len(args.files) != 1:
        fail(comm, f"sphve post: give one file ({len(args.files)} given); several runs go with --benchmark")
    path = args.files[0]
    try:
        with h5py.File(path, "r") as f:
            particles, observables = "particles" in f, "observables" in f
    except OSError as exc:
        fail(comm, f"{path}: cannot open it as HDF5 ({exc})")
    stem = os.path.splitext(path)[0]
    chosen = args.csv or args.trajectory or args.slice or args.rheology
    try:
        bodies = post.bodies_file_of(path)
        have_bodies = os.path.exists(bodies)
        if args.csv or (not chosen and have_bodies):
            out = args.csv or stem + "-bodies.csv"
            n = post.bodies_csv(path, out)
            logs.get().info(f"wrote {out} ({n} lines)")
        spheres = have_bodies and "spheres/position" in post.read_observables(bodies)
        if args.trajectory or (not chosen and spheres):
            out = args.trajectory or stem + "-trajectories.png"
            n = post.trajectory_plot(path, out, args.trajectory_plane)
            logs.get().info(f"wrote {out} ({n} spheres)")
        stress = have_bodies and "stress/total" in post.read_observables(bodies)
        if args.rheology or (not chosen and stress):
            out = args.rheology or stem + "-rheology.png"
            r = post.rheology_plot(path, out)
            logs.get().info(f"wrote {out}; from t = {r['from_time']:.4g}, block averages: " + ", ".join(
                f"{k} = {r[k]['mean']:.5g} +- {r[k]['error']:.2g}" for k in ("eta_r", "N1", "N2")))
        if args.slice or (not chosen and particles):
            out = args.slice or f"{stem}-slice.png"
            field, t, lo, hi, where = post.slice_plot(path, out, args.field, args.plane, args.frame)
            logs.get().info(f"wrote {out} ({field} on the lattice plane {where} nearest --plane "
                            f"{args.plane}, at t = {t:.4g}: {lo:.4g} .. {hi:.4g})")
    except (ValueError, KeyError, IndexError) as exc:
        fail(comm, f"sphve post {path}: {exc}")
    if not (particles or observables):
        fail(comm, f"{path}: not an sphve output file (no particles, no observables)")
    return 0


def _post_benchmark(args, comm):
    """`sphve post --benchmark BENCH RUN...`: the paper figure of a benchmark from its runs, and one line (or
    JSON object) per run with the measured quantity."""
    from ..analysis.paper_figures import benchmark_figure

    png = args.png or f"{args.benchmark}.png"
    try:
        rows = benchmark_figure(args.benchmark, args.files, png)
    except (ValueError, KeyError, IndexError, OSError) as exc:
        fail(comm, f"sphve post --benchmark {args.benchmark}: {exc}")
    for r in rows:
        if args.json:
            print(logs.json_line(r), flush=True)
        else:
            logs.get().info("  ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                      for k, v in r.items() if not isinstance(v, list)))
    logs.get().info(f"wrote {png} ({len(rows)} runs)")
    return 0
