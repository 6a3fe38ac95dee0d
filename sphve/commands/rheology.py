"""A phi x Wi grid of Lees-Edwards suspensions beside their matrix-only runs: `sphve rheology`."""

import argparse
import math
import sys

from ._common import fail, float_list, int_list, number


def _weissenbergs(text):
    """An argparse type: comma-separated finite numbers >= 0 (Wi = 0: a Newtonian matrix)."""
    try:
        items = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a comma-separated list like 0,1") from None
    if not all(math.isfinite(v) and v >= 0 for v in items):
        raise argparse.ArgumentTypeError(f"{text!r}: every Wi must be finite and >= 0")
    return items

NAME = "rheology"
HELP = "a rheometer: eta_r, N1, N2 and the stress by parts over a phi x Wi grid of sheared suspensions"


def add_arguments(p):
    """The options of `sphve rheology`."""
    p.add_argument("--phi", type=float_list("0.1,0.2"), default=[0.1], help="volume fractions (default 0.1)")
    p.add_argument("--wi", type=_weissenbergs, default=[0.0],
                   help="Weissenberg numbers lambda rate (0: a Newtonian matrix; default 0)")
    p.add_argument("--seeds", type=int_list(0, "1,2,3"), default=[1], help="random placements (default 1)")
    p.add_argument("--a-dx", type=number(2.0, float), default=3.0, help="sphere radius in dx (default 3)")
    p.add_argument("--box", type=number(4.0, float), default=8.0,
                   help="box edge in sphere radii (default 8, the suspension-rheology scene's)")
    p.add_argument("--re", type=number(0.0, float, strict=True), default=0.02,
                   help="particle Reynolds number rho rate a^2 / eta (default 0.02)")
    p.add_argument("--beta", type=number(0.0, float), default=0.5,
                   help="solvent fraction eta_s / eta of the Oldroyd-B matrix (default 0.5)")
    p.add_argument("--strain", type=float_list("1,2"),
                   help="start-up,window in strain (default: 1,2 Newtonian; max(3, 3 Wi),3 with a polymer)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scene key in every run, the matrix runs too but for suspension.* keys "
                   "(repeatable; e.g. suspension.placement='relaxed' at phi 0.4)")
    p.add_argument("--out", help="JSON-lines file the rows are appended to; points already in it are skipped")
    p.add_argument("--state", metavar="DIR",
                   help="run each point restartable within itself: its state is saved in DIR on SIGTERM or "
                   "SIGUSR1 (exit 128 + the signal), after --piece seconds (exit 75) and every "
                   "--checkpoint-wall seconds, and the same command continues it")
    p.add_argument("--piece", type=number(0.0, float), metavar="SECONDS",
                   help="with --state: save the running point and stop after SECONDS of wall time (exit 75)")
    p.add_argument("--checkpoint-wall", type=number(0.0, float, strict=True), metavar="SECONDS",
                   help="with --state: also save the running point every SECONDS of wall time")
    p.add_argument("--dry-run", action="store_true", help="list the points and their planned cost only")


def run(args, comm):
    """Run every point of the grid not yet in --out (matrix runs first), one JSON row each."""
    from ..run.logs import json_line
    from ..validation.rheometer import done_rows, grid, overrides

    if args.strain is not None and (len(args.strain) != 2 or min(args.strain) <= 0):
        fail(comm, f"--strain {','.join(map(str, args.strain))}: two positive numbers, start-up,window")
    for phi in args.phi:
        if not 0 < phi < 0.6:
            fail(comm, f"--phi {phi}: must be in (0, 0.6)")
    if args.state is None and (args.piece is not None or args.checkpoint_wall is not None):
        flag = "--piece" if args.piece is not None else "--checkpoint-wall"
        fail(comm, f"{flag}: needs --state DIR (where the running point's state is saved)")
    seeds = list(args.seeds)
    points = grid(args.phi, args.wi, seeds, args.a_dx, args.box, args.re, args.beta, args.strain)
    if args.dry_run:
        from ..run.resources import plan
        from ..scene import load_scene

        for p in points:
            name, over = overrides(p, args.set)
            pl = plan(load_scene(name, over), comm.Get_size())
            if comm.Get_rank() == 0:
                print(json_line({"point": p.__dict__, "plan": pl}))
        return 0
    import contextlib

    from ..run.signals import StopSignals
    from ..validation.rheometer import Pieces

    done = done_rows(args.out)
    with StopSignals() if args.state else contextlib.nullcontext() as signals:
        pieces = Pieces(args.state, signals, args.piece, args.checkpoint_wall) if args.state else None
        return _run_points(comm, args, points, done, pieces)


def _run_points(comm, args, points, done, pieces):
    """Measure the points not in ``done``, writing each row; 0, or a stopped piece's exit status."""
    import time
    from dataclasses import asdict

    from ..run import smoke
    from ..validation.rheometer import PieceStop, StateError, measure, with_matrix

    for p in points:
        if p.key() in done:
            continue
        t0 = time.perf_counter()
        try:
            row = measure(p, comm, args.set, pieces)
        except smoke.SmokeStop as exc:  # the shortened form (SPHVE_SMOKE): a row that says so (not resumed)
            _write(comm, args.out, {"point": asdict(p), "key": p.key(), **smoke.result(exc, t0)})
            continue
        except PieceStop as exc:
            if comm.Get_rank() == 0:
                print(f"sphve rheology: {p.kind} point wi={p.wi:g} phi={p.phi:g} seed={p.seed}: {exc} in "
                      f"{args.state}; run the same command again to continue", file=sys.stderr, flush=True)
            return exc.code
        except StateError as exc:  # a saved state that does not fit this command
            fail(comm, str(exc), code=1)
        if p.kind == "suspension":
            ref = done.get(p.matrix().key())
            if ref is None:
                fail(comm, f"no matrix row for {p.key()} (the matrix run comes first in the grid)", code=1)
            row = with_matrix(row, ref)
        done[p.key()] = row
        _write(comm, args.out, row)
        if pieces is not None:
            if comm.Get_rank() == 0:
                pieces.done(p)
            comm.Barrier()
    return 0


def _write(comm, out, row):
    """Print the row on rank 0 and append it to ``out`` (if given)."""
    from ..run.logs import json_line

    if comm.Get_rank() == 0:
        line = json_line(row)
        print(line, flush=True)
        if out:
            with open(out, "a") as f:
                f.write(line + "\n")
