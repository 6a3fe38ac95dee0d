"""What a run costs before it starts: `sphve plan`."""

from ..run import logs
from ._common import number

NAME = "plan"
HELP = "what a run costs before it starts: particles, dt, steps, memory, time"


def add_arguments(p):
    """The options of `sphve plan`."""
    p.add_argument("scene")
    p.add_argument("--ranks", type=number(1), default=1, help="ranks of the planned run (default 1)")
    p.add_argument("--threads", type=number(1), default=1, help="numba threads per rank (default 1)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a scene key")
    p.add_argument("--t-end", type=float, help="override time.t_end")
    p.add_argument("--json", action="store_true", help="one JSON object")


def run(args, comm):
    """What a run costs before it starts: particles, dt and its limit, steps, memory, time."""
    from ..run.resources import plan
    from ..scene import load_scene

    overrides = list(args.set or [])
    if args.t_end is not None:
        overrides.append(f"time.t_end={args.t_end}")
    r = plan(load_scene(args.scene, overrides), args.ranks, args.threads)
    if args.json:
        logs.get().info(logs.json_line(r))
        return 0
    log = logs.get()
    kinds = ", ".join(f"{n:,} {k}" for k, n in r["n_of_kinds"].items() if n)
    factor = "" if r["dt_factor"] is None else f" x {r['dt_factor']:g} (time.{r['dt_limit']}_factor)"
    log.info(f"{r['scene']}: {r['n_particles']:,} particles ({kinds}); dt = {r['dt']:.4e} set by the "
             f"{r['dt_limit']} limit{factor} (the run may shrink it after its first accelerations); "
             f"{r['steps']:,} steps to t = {r['t_end']:g}")
    if r["numbers"]:
        from ..scene.numbers import describe

        log.info(describe(r["numbers"]))
    log.info(f"memory ~{r['memory_bytes'] / 1e9:.3g} GB in all ({r['bytes_per_particle']:.0f} B per "
             f"particle, {r['workload']} as measured by sphve bench, + 150 MB per rank)")
    h = r["predicted_wall_s"] / 3600
    log.info(f"predicted wall time on {r['ranks']} rank(s) x {r['threads']} thread(s): "
             f"{r['predicted_wall_s']:.4g} s ({h:.3g} h), {r['predicted_core_hours']:.3g} core-hours "
             f"(throughput: {r['throughput_source']})")
    return 0
