"""Compile the built-in scenes' kernels into the cache: `sphve warm`."""

import time

from ._common import fail, number

NAME = "warm"
HELP = "compile the built-in scenes' kernels into the cache (set-up runs it)"


def add_arguments(p):
    """The options of `sphve warm`."""
    p.add_argument("scenes", nargs="*", help="built-in scenes (default: all)")
    p.add_argument("--limit", type=number(1, unit=" particle"), default=120_000,
                   help="skip scenes with more particles (default 120,000: the -paper scenes, whose kernels "
                   "are their -small siblings')")


def run(args, comm):
    """Compile the kernels of the built-in scenes into the kernel cache (`sphve.run.warm`), on rank 0 only."""
    from ..run.warm import warm
    from ..scene import builtin_scenes

    names = args.scenes or None
    unknown = [n for n in names or [] if n not in builtin_scenes()]
    if unknown:
        fail(comm, f"unknown built-in scene {unknown[0]!r}; scenes: {', '.join(builtin_scenes())}")
    if comm.Get_rank() == 0:
        t0 = time.perf_counter()
        done = warm(names, args.limit, print)
        ran = sum(1 for v in done.values() if v is not None)
        print(f"warmed {ran} scene(s) in {time.perf_counter() - t0:.1f} s", flush=True)
    return 0
