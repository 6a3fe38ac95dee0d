"""Command line: `sphve run | scenes | warm | info | validate | bench | study | plan | stability | post |
profile`; runs unchanged under `mpiexec -n N`."""

import argparse
import os
import sys
import time

from . import logs, smoke
from .launch import LAUNCHER_HELP


def _comm():
    from mpi4py import MPI

    return MPI.COMM_WORLD


def _fail(comm, msg, code=2):
    """Report a user error on rank 0 as one line and exit with `code` on every rank."""
    logs.configure(comm).error(f"sphve: error: {msg}")
    sys.exit(code)


#: The scene keys a restart may change: when and what it writes, not the physics it continues.
RESTART_KEYS = ("time.t_end", "time.max_steps", "output.")


def cmd_run(args, comm):
    """Run a scene file or built-in, or continue a checkpoint (--restart)."""
    from .runner import run_scene
    from .scene import SceneError, load_scene

    overrides = list(args.set or [])
    if args.t_end is not None:
        overrides.append(f"time.t_end={args.t_end}")
    if args.checkpoint_wall is not None and not args.checkpoint_wall > 0:
        _fail(comm, f"--checkpoint-wall {args.checkpoint_wall}: must be > 0 seconds")
    if args.max_steps is not None and args.max_steps < 1:
        _fail(comm, f"--max-steps {args.max_steps}: must be >= 1")
    if args.restart is None:
        if args.scene is None:
            _fail(comm, "give a scene (a TOML file or a built-in name, see `sphve scenes`) or --restart FILE")
        scene = load_scene(args.scene, overrides)
    else:
        from .io.checkpoint import read_header

        if args.scene is not None:
            _fail(comm, f"--restart takes no scene ({args.scene!r}): the scene is in the checkpoint")
        for item in overrides:
            key = item.split("=", 1)[0].strip()
            if not (key in RESTART_KEYS or key.startswith("output.")):
                raise SceneError(f"--set {item}: a restart may change only time.t_end, time.max_steps and "
                                 "output.* (the physics continues as checkpointed)", key)
        scene = load_scene(read_header(args.restart)["scene"], overrides)
    max_memory = None
    if args.max_memory is not None:
        from .resources import parse_size

        try:
            max_memory = parse_size(args.max_memory)
        except ValueError as exc:
            _fail(comm, str(exc))
    sim, _ = run_scene(scene, comm, out_dir=args.out, max_steps=args.max_steps, overwrite=args.overwrite,
                       restart=args.restart, checkpoint_wall=args.checkpoint_wall, max_memory=max_memory)
    if sim.stop_signal is not None:
        from .signals import name_of

        ck = os.path.join(args.out, "checkpoint.h5")
        logs.get().info(f"sphve: stopped by {name_of(sim.stop_signal)} at step {sim.step_count} "
                        f"(t = {sim.t:.6g}); checkpoint {ck}; continue with: sphve run --restart {ck} "
                        f"--out {args.out}")
        return 128 + int(sim.stop_signal)
    return 0


def cmd_scenes(args, comm):
    """List the built-in scenes, one line each."""
    from .scene import builtin_scenes

    scenes = builtin_scenes()
    width = max(len(n) for n in scenes)
    for name, desc in sorted(scenes.items()):
        logs.get().info(f"{name:<{width}}  {desc}")
    return 0


def cmd_warm(args, comm):
    """Compile the kernels of the built-in scenes into the kernel cache (`sphve.warm`), on rank 0 only."""
    from .scene import builtin_scenes
    from .warm import warm

    names = args.scenes or None
    unknown = [n for n in names or [] if n not in builtin_scenes()]
    if unknown:
        _fail(comm, f"unknown built-in scene {unknown[0]!r}; scenes: {', '.join(builtin_scenes())}")
    if args.limit < 1:
        _fail(comm, f"--limit {args.limit}: must be >= 1 particle")
    if comm.Get_rank() == 0:
        t0 = time.perf_counter()
        done = warm(names, args.limit, print)
        ran = sum(1 for v in done.values() if v is not None)
        print(f"warmed {ran} scene(s) in {time.perf_counter() - t0:.1f} s", flush=True)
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
        verdict = verdict_of(res)
        ok &= verdict != "FAIL"
        if args.json:
            logs.get().info(logs.json_line(res))
            continue
        cost = (f"  [{res['n_particles']} particles, {res['ranks']} ranks, {res['steps']} steps, "
                f"{res['wall_s']:.1f} s]" + (f" with {' '.join(args.set)}" if args.set else ""))
        if verdict == "smoke":
            why = res.get("smoke_reason", "SPHVE_SMOKE: cut short, nothing measured")
            logs.get().info(f"{res['case']}: smoke run ({why}){cost}")
            continue
        tol = "report only" if res["tolerance"] is None else f"tolerance {res['tolerance']:.1%}"
        logs.get().info(f"{res['case']}: {res['quantity']} error {res['error']:.3%} ({tol}) -> "
                        f"{verdict.upper() if verdict == 'pass' else verdict}{cost}")
    return 0 if ok else 1


def verdict_of(res):
    """A validation result's verdict: "pass", "FAIL", "report" (no tolerance) or "smoke" (no verdict)."""
    if res.get("result"):
        return res["result"]
    if res["tolerance"] is None:
        return "report"
    return "pass" if res["passed"] else "FAIL"


def cmd_profile(args, comm):
    """Plot the channel velocity profile of an output file against the analytic solution."""
    from .post import profile_plot

    if comm.Get_rank() == 0:  # a serial post-processing step: rank 0 reads and plots
        worst = profile_plot(args.file, args.png)
        logs.get().info(f"wrote {args.png}; max |u - u_exact| over the plotted snapshots = {worst:.4g}")
    return 0


def _without_launch_options(argv):
    """A command line without its --ranks/--launcher options (either `--opt V` or `--opt=V`): what the
    launched ranks run."""
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
        elif a in ("--ranks", "--launcher"):
            skip = True
        elif not a.startswith(("--ranks=", "--launcher=")):
            out.append(a)
    return out


def cmd_study(args, comm):
    """A validation case at a ladder of resolutions: error against run time, for each model asked."""
    from .study import STUDIES, plot, run_study, write_tables

    if args.case not in STUDIES:
        _fail(comm, f"unknown study case {args.case!r}; cases: {', '.join(STUDIES)}")
    if args.ranks is not None and args.ranks != comm.Get_size():
        if args.ranks < 1:
            _fail(comm, f"--ranks {args.ranks}: must be >= 1")
        if comm.Get_size() > 1:
            _fail(comm, f"--ranks {args.ranks}: already running on {comm.Get_size()} ranks; launch once")
        from .launch import LaunchError, python_job, run

        try:
            cmd, env = python_job(args.ranks, ["-m", "sphve.cli", *_without_launch_options(sys.argv[1:])],
                                  template=args.launcher)
            run(cmd, env)
        except (LaunchError, ValueError) as exc:
            _fail(comm, str(exc), code=1)
        return 0
    try:
        levels = [int(v) for v in args.res.split(",")] if args.res else None
    except ValueError:
        _fail(comm, f"--res {args.res!r}: expected a comma-separated list of integers, e.g. 10,20,40")
    if levels and (len(levels) < 2 or min(levels) < 2):
        _fail(comm, f"--res {args.res!r}: at least two levels, each >= 2")
    models = args.models.split(",")
    for m in models:
        from .scene.schema import MODELS

        if m not in MODELS:
            _fail(comm, f"--models {args.models!r}: {m!r} is not one of {', '.join(MODELS)}")

    def report(row):
        if args.json:
            logs.get().info(logs.json_line(row))
        else:
            order = "" if row.get("order") is None else f", order {row['order']:.2f}"
            head = f"{row['case']} [{' '.join(row['overrides'])}] {row['res_name']} = {row['res']}"
            logs.get().info(f"{head}: {row['n_particles']} particles, {row['steps']} steps, wall "
                            f"{row['wall_s']:.1f} s (predicted {row['predicted_wall_s']:.1f} s), "
                            + ("smoke run (SPHVE_SMOKE), nothing measured" if row.get("result") == "smoke"
                               else f"error {row['error']:.4%}{order}"))

    series = []
    for m in models:
        rows = run_study(args.case, comm, levels, [f"model={m}", *(args.set or [])], report)
        series.append((f"model = {m!r}" + (f", {' '.join(args.set)}" if args.set else ""), rows))
    if comm.Get_rank() == 0 and args.out:
        stem = f"study-{args.case}" + (f"-{args.tag}" if args.tag else "")
        paths = write_tables([r for _, rows in series for r in rows], args.out, stem)
        png = plot(series, os.path.join(args.out, stem + ".png"),
                   f"{args.case}: error against wall time on {comm.Get_size()} rank(s)")
        logs.get().info(f"wrote {paths[0]}, {paths[1]}, {png}")
    return 0


def cmd_plan(args, comm):
    """What a run costs before it starts: particles, dt and its limit, steps, memory, time."""
    from .resources import plan
    from .scene import load_scene

    if args.ranks < 1 or args.threads < 1:
        _fail(comm, f"--ranks {args.ranks} --threads {args.threads}: both must be >= 1")
    overrides = list(args.set or [])
    if args.t_end is not None:
        overrides.append(f"time.t_end={args.t_end}")
    r = plan(load_scene(args.scene, overrides), args.ranks, args.threads)
    if args.json:
        logs.get().info(logs.json_line(r))
        return 0
    log = logs.get()
    kinds = ", ".join(f"{n:,} {k}" for k, n in r["n_of_kinds"].items() if n)
    log.info(f"{r['scene']}: {r['n_particles']:,} particles ({kinds}); dt = {r['dt']:.4e} set by the "
             f"{r['dt_limit']} limit (the run may shrink it after its first accelerations); "
             f"{r['steps']:,} steps to t = {r['t_end']:g}")
    if r["numbers"]:
        from .scene.numbers import describe

        log.info(describe(r["numbers"]))
    log.info(f"memory ~{r['memory_bytes'] / 1e9:.3g} GB in all ({r['bytes_per_particle']:.0f} B per "
             f"particle, {r['workload']} as measured by sphve bench, + 150 MB per rank)")
    h = r["predicted_wall_s"] / 3600
    log.info(f"predicted wall time on {r['ranks']} rank(s) x {r['threads']} thread(s): "
             f"{r['predicted_wall_s']:.4g} s ({h:.3g} h), {r['predicted_core_hours']:.3g} core-hours "
             f"(throughput: {r['throughput_source']})")
    return 0


def cmd_stability(args, comm):
    """The stability matrix: each cell stable, or stopped / refused with the exact reason."""
    from .stability import run_matrix

    def report(row):
        if args.json:
            logs.get().info(logs.json_line(row))
        else:
            what = row["outcome"] + (f": {row['reason']}" if row["reason"] else "")
            logs.get().info(f"{row['group']:17s} {row['cell']:38s} {row['steps']:4d} steps  {what}")

    run_matrix(comm, quick=args.quick, report=report)
    return 0


def cmd_post(args, comm):
    """Post-process an output file: body trajectories to CSV and a plot, a 2D slice of Tr(c) or |u|."""
    from . import post

    if comm.Get_rank() != 0:  # serial: rank 0 reads and plots
        return 0
    import h5py

    if args.benchmark:
        return _post_benchmark(args, comm)
    if len(args.files) != 1:
        _fail(comm, f"sphve post: give one file ({len(args.files)} given); several runs go with --benchmark")
    path = args.files[0]
    try:
        with h5py.File(path, "r") as f:
            particles, observables = "particles" in f, "observables" in f
    except OSError as exc:
        _fail(comm, f"{path}: cannot open it as HDF5 ({exc})")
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
        _fail(comm, f"sphve post {path}: {exc}")
    if not (particles or observables):
        _fail(comm, f"{path}: not an sphve output file (no particles, no observables)")
    return 0


def _post_benchmark(args, comm):
    """`sphve post --benchmark BENCH RUN...`: the paper figure of a benchmark from its runs, and one line (or
    JSON object) per run with the measured quantity."""
    from .paper_figures import benchmark_figure

    png = args.png or f"{args.benchmark}.png"
    try:
        rows = benchmark_figure(args.benchmark, args.files, png)
    except (ValueError, KeyError, IndexError, OSError) as exc:
        _fail(comm, f"sphve post --benchmark {args.benchmark}: {exc}")
    for r in rows:
        if args.json:
            print(logs.json_line(r), flush=True)
        else:
            logs.get().info("  ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                      for k, v in r.items() if not isinstance(v, list)))
    logs.get().info(f"wrote {png} ({len(rows)} runs)")
    return 0


def cmd_bench(args, comm):
    """Benchmark standard workloads on several layouts (each in its own mpiexec)."""
    from .bench import WORKLOADS, check_size, launch
    from .launch import LaunchError, check_template

    workloads = args.workloads.split(",") if args.workloads else list(WORKLOADS)
    if smoke.active():  # the shortened form: the smallest box every workload builds, one timed step
        args.n, args.steps, args.repeat, args.no_start_up = min(args.n, 21), 1, 1, True
        logs.get().info(f"smoke run ({smoke.ENV_STEPS}): --n {args.n} --steps 1 --repeat 1, no start-up "
                        "measurement; the figures mean nothing")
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
    try:
        check_template(args.launcher)
        launch(layouts, workloads, args.n, args.steps, args.json, args.repeat, args.launcher)
    except (LaunchError, ValueError) as exc:
        _fail(comm, str(exc), code=1)
    if not args.no_start_up:
        from .bench import start_up

        start_up(args.json)
    return 0


def build_parser():
    """The argparse tree of all sub-commands."""
    ap = argparse.ArgumentParser(prog="sphve", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a scene (TOML file or built-in name)")
    r.add_argument("scene", nargs="?", help="TOML file or built-in name (none with --restart)")
    r.add_argument("--out", default=".", help="output directory (default: .)")
    r.add_argument("--overwrite", action="store_true",
                   help="replace the results of an earlier run in --out (refused otherwise)")
    r.add_argument("--restart", metavar="CHECKPOINT",
                   help="continue the run saved in CHECKPOINT (e.g. OUT/checkpoint.h5); its files in --out "
                   "are continued when --out is the checkpoint's folder")
    r.add_argument("--checkpoint-wall", type=float, metavar="SECONDS",
                   help="also write the checkpoint every SECONDS of wall time")
    r.add_argument("--max-memory", metavar="SIZE",
                   help="refuse a scene whose estimated memory (all ranks) exceeds SIZE, e.g. 20G")
    r.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scene key, e.g. fluid.beta=0.5")
    r.add_argument("--t-end", type=float, help="override time.t_end")
    r.add_argument("--max-steps", type=int,
                   help="stop at this step of the whole simulation (a restart continues to it)")
    r.set_defaults(func=cmd_run)
    s = sub.add_parser("scenes", help="list built-in scenes")
    s.set_defaults(func=cmd_scenes)
    wm = sub.add_parser("warm", help="compile the built-in scenes' kernels into the cache (set-up runs it)")
    wm.add_argument("scenes", nargs="*", help="built-in scenes (default: all)")
    wm.add_argument("--limit", type=int, default=120_000,
                    help="skip scenes with more particles (default 120,000: the -paper scenes, whose kernels "
                    "are their -small siblings')")
    wm.set_defaults(func=cmd_warm)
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
    b.add_argument("--launcher", default=None, help=LAUNCHER_HELP)
    b.set_defaults(func=cmd_bench)
    sy = sub.add_parser("study", help="a validation case at a ladder of resolutions: error against run time")
    sy.add_argument("case", help="couette-startup, poiseuille-startup, sphere-rotation-newtonian, "
                    "periodic-array-drag, squeeze-pair, sphere-rotation-de1")
    sy.add_argument("--res", help="comma-separated resolution levels (default: the case's ladder)")
    sy.add_argument("--models", default="sphve",
                    help="comma-separated models, e.g. sphve,paper (default sphve)")
    sy.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a scene key at every level")
    sy.add_argument("--ranks", type=int, help="launch the study on N ranks (see --launcher)")
    sy.add_argument("--launcher", default=None, help=LAUNCHER_HELP)
    sy.add_argument("--out", help="folder for the CSV and Markdown tables and the plot")
    sy.add_argument("--tag", help="suffix of the output names (e.g. the lever being varied)")
    sy.add_argument("--json", action="store_true", help="one JSON object per level and line")
    sy.set_defaults(func=cmd_study)
    pl = sub.add_parser("plan", help="what a run costs before it starts: particles, dt, steps, memory, time")
    pl.add_argument("scene")
    pl.add_argument("--ranks", type=int, default=1, help="ranks of the planned run (default 1)")
    pl.add_argument("--threads", type=int, default=1, help="numba threads per rank (default 1)")
    pl.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a scene key")
    pl.add_argument("--t-end", type=float, help="override time.t_end")
    pl.add_argument("--json", action="store_true", help="one JSON object")
    pl.set_defaults(func=cmd_plan)
    st = sub.add_parser("stability", help="short runs on stiff and extreme parameters: stable or why not")
    st.add_argument("--quick", action="store_true", help="the subset the test suite runs (under a minute)")
    st.add_argument("--json", action="store_true", help="one JSON object per cell and line")
    st.set_defaults(func=cmd_stability)
    po = sub.add_parser("post", help="body trajectories (CSV, plot), 2D slices of Tr(c) or |u| of output")
    po.add_argument("files", nargs="+", metavar="file",
                    help="a particle file (e.g. OUT/sphve.h5) or the per-body file (OUT/bodies.h5); with "
                    "--benchmark, the runs (folders or any file in them)")
    po.add_argument("--benchmark", choices=["rotation", "migration", "pair", "sedimentation"],
                    help="the paper figure of a benchmark from several runs (Fig. 2, 3-4, 5/8, 9)")
    po.add_argument("--png", help="image of --benchmark (default: BENCH.png)")
    po.add_argument("--json", action="store_true", help="with --benchmark: one JSON object per run")
    po.add_argument("--csv", metavar="FILE", help="write the per-body rows as CSV")
    po.add_argument("--trajectory", metavar="PNG", help="plot the sphere trajectories")
    po.add_argument("--rheology", metavar="PNG", help="plot eta_r(t), N1(t), N2(t) of a Lees-Edwards run "
                    "(running and block averages)")
    po.add_argument("--trajectory-plane", default="xz", choices=["xz", "xy", "yz", "zx"],
                    help="plane of the trajectory plot (default xz: flow, gradient)")
    po.add_argument("--slice", metavar="PNG", help="plot a 2D slice of --field on --plane at --frame")
    po.add_argument("--field", default="auto", choices=["auto", "trc", "speed"],
                    help="slice field: Tr(c), the speed |u|, or auto (Tr(c) with a polymer)")
    po.add_argument("--plane", default="y", help="slice plane AXIS or AXIS=VALUE, taken to the nearest "
                    "lattice plane of the particles (default: the mid y plane)")
    po.add_argument("--frame", type=int, default=-1, help="frame index of the slice (default -1: the last)")
    po.set_defaults(func=cmd_post)
    pr = sub.add_parser("profile", help="plot u_x(z) of a channel run against the analytic solution")
    pr.add_argument("file", help="H5MD file written by `sphve run`")
    pr.add_argument("--png", default="profile.png", help="output image (default: profile.png)")
    pr.set_defaults(func=cmd_profile)
    return ap


def main(argv=None):
    """Entry point of the `sphve` script: user errors end every rank with one line and exit 2, a closed stdout
    quietly with 141; any other exception on one rank prints its traceback and aborts the whole job."""
    args = build_parser().parse_args(argv)
    comm = _comm()
    logs.configure(comm)
    from decomposition import DecompositionError

    from .guards import GuardViolation
    from .io.checkpoint import CheckpointError
    from .io.paths import OutputPathError
    from .resources import ResourceError
    from .scene import SceneError
    from .timestep import TimeStepError

    try:
        code = args.func(args, comm)
        sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's flush at exit
        return code
    except (SceneError, TimeStepError, DecompositionError, OutputPathError, CheckpointError,
            ResourceError) as exc:
        _fail(comm, str(exc))
    except GuardViolation as exc:  # the run went wrong: every rank stopped together (exit 3)
        files = getattr(exc, "files", None)
        where = f"; last frame in {files[0]}, its state in {files[1]}" if files else ""
        logs.configure(comm).error(f"sphve: stopped: {exc}{where}")
        sys.exit(3)
    except BrokenPipeError:  # stdout closed early (`sphve scenes | head -1`): no traceback
        return closed_stdout(comm)
    except SystemExit:
        raise
    except BaseException as exc:  # a bug, a crash, a KeyboardInterrupt: end the job on every rank
        abort_job(comm, exc)


def closed_stdout(comm):
    """End a command whose reader has gone quietly with 141 (128 + SIGPIPE, as a process killed by the closed
    pipe); stdout is pointed at /dev/null for the flush at exit, and several ranks end together."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (AttributeError, OSError, ValueError):  # no file descriptor (a captured stream): nothing to flush
        pass
    if comm.Get_size() > 1:
        comm.Abort(141)
    return 141


def abort_job(comm, exc):
    """Print the traceback with the rank, then MPI Abort (several ranks) or exit 1 (one)."""
    import traceback

    rank, size = comm.Get_rank(), comm.Get_size()
    sys.stderr.write(f"sphve: rank {rank} of {size}: unexpected {type(exc).__name__}: {exc}\n")
    traceback.print_exc(file=sys.stderr)
    sys.stderr.flush()
    if size > 1:
        comm.Abort(1)
    sys.exit(1)


if __name__ == "__main__":
    sys.exit(main())
