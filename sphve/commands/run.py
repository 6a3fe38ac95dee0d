"""Run a scene file or built-in, or continue a checkpoint: `sphve run`."""

import os

from ..run import logs
from ._common import fail, number

NAME = "run"
HELP = "run a scene (TOML file or built-in name)"


def add_arguments(p):
    """The options of `sphve run`."""
    p.add_argument("scene", nargs="?", help="TOML file or built-in name (none with --restart)")
    p.add_argument("--out", default=".", help="output directory (default: .)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the results of an earlier run in --out (refused otherwise)")
    p.add_argument("--restart", metavar="CHECKPOINT",
                   help="continue the run saved in CHECKPOINT (e.g. OUT/checkpoint.h5); its files in --out "
                   "are continued when --out is the checkpoint's folder")
    p.add_argument("--checkpoint-wall", type=number(0, float, strict=True, unit=" seconds"),
                   metavar="SECONDS",
                   help="also write the checkpoint every SECONDS of wall time")
    p.add_argument("--max-memory", metavar="SIZE",
                   help="refuse a scene whose estimated memory (all ranks) exceeds SIZE, e.g. 20G")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scene key, e.g. fluid.beta=0.5")
    p.add_argument("--t-end", type=float, help="override time.t_end")
    p.add_argument("--max-steps", type=number(1),
                   help="stop at this step of the whole simulation (a restart continues to it)")


#: The scene keys a restart may change: when and what it writes, not the physics it continues.
RESTART_KEYS = ("time.t_end", "time.max_steps", "output.")


def run(args, comm):
    """Run a scene file or built-in, or continue a checkpoint (--restart)."""
    from ..run.runner import run_scene
    from ..scene import SceneError, load_scene

    overrides = list(args.set or [])
    if args.t_end is not None:
        overrides.append(f"time.t_end={args.t_end}")
    if args.restart is None:
        if args.scene is None:
            fail(comm, "give a scene (a TOML file or a built-in name, see `sphve scenes`) or --restart FILE")
        scene = load_scene(args.scene, overrides)
    else:
        from ..io.checkpoint import read_header

        if args.scene is not None:
            fail(comm, f"--restart takes no scene ({args.scene!r}): the scene is in the checkpoint")
        for item in overrides:
            key = item.split("=", 1)[0].strip()
            if not (key in RESTART_KEYS or key.startswith("output.")):
                raise SceneError(f"--set {item}: a restart may change only time.t_end, time.max_steps and "
                                 "output.* (the physics continues as checkpointed)", key)
        scene = load_scene(read_header(args.restart)["scene"], overrides)
    max_memory = None
    if args.max_memory is not None:
        from ..run.resources import parse_size

        try:
            max_memory = parse_size(args.max_memory)
        except ValueError as exc:
            fail(comm, str(exc))
    sim, _, stop_signal = run_scene(scene, comm, out_dir=args.out, max_steps=args.max_steps,
                                    overwrite=args.overwrite, restart=args.restart,
                                    checkpoint_wall=args.checkpoint_wall, max_memory=max_memory)
    if stop_signal is not None:
        from ..run.signals import name_of

        ck = os.path.join(args.out, "checkpoint.h5")
        logs.get().info(f"sphve: stopped by {name_of(stop_signal)} at step {sim.step_count} "
                        f"(t = {sim.t:.6g}); checkpoint {ck}; continue with: sphve run --restart {ck} "
                        f"--out {args.out}")
        return 128 + int(stop_signal)
    return 0
