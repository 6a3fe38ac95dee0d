"""How long a first run of each built-in scene takes to get through its first step, as a new user runs it.

    source scripts/mpi-env.sh; .venv/bin/python scripts/performance/first_step.py \\
        [--ranks 1,2] [--limit 120000]

Runs `sphve run NAME --max-steps 1` in a fresh process (through `mpiexec -n P` for P > 1) for every
built-in scene up to ``limit`` particles and prints, per scene and rank count, the seconds from launch
to the process's exit (imports, set-up, the first rate evaluation, step 1 and writing its output: an
upper bound of the time to the first step's start) and the runner's own wall clock at the end of step 1.
Run after `sphve warm` (make setup does it); the target is 5 s.
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time

from sphve.run.resources import count_particles
from sphve.scene import builtin_scenes, load_scene

STEP = re.compile(r"step\s+1/\S+.*wall=\s*([0-9.]+)s")


def first_step(name, ranks, tmp):
    """(seconds launch to exit, runner's wall at step 1) of one fresh `sphve run` of scene ``name``."""
    sphve = os.path.join(os.path.dirname(sys.executable), "sphve")
    cmd = [sphve, "run", name, "--max-steps", "1", "--out", os.path.join(tmp, f"{name}-{ranks}")]
    if ranks > 1:
        cmd = ["mpiexec.openmpi", "-n", str(ranks)] + cmd
    env = dict(os.environ, NUMBA_NUM_THREADS="1" if ranks > 1 else os.environ.get("NUMBA_NUM_THREADS", "1"))
    t0 = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
    total = time.perf_counter() - t0
    m = STEP.search(out.stdout + out.stderr)
    return total, float(m.group(1)) if m else float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--limit", type=int, default=120_000)
    ap.add_argument("--scenes", default=None, help="comma-separated built-in names (default: all)")
    args = ap.parse_args(argv)
    ranks = [int(r) for r in args.ranks.split(",")]
    print("| scene | particles | " + " | ".join(f"{r} rank(s): launch to exit s (run wall at step 1)"
                                                for r in ranks) + " |")
    print("|---|---|" + "---|" * len(ranks))
    worst = 0.0
    with tempfile.TemporaryDirectory(prefix="sphve-first-") as tmp:
        for name in args.scenes.split(",") if args.scenes else builtin_scenes():
            n = count_particles(load_scene(name))
            if n > args.limit:
                continue
            cells = []
            for r in ranks:
                total, wall = first_step(name, r, tmp)
                worst = max(worst, total)
                cells.append(f"{total:.1f} ({wall:.1f})")
            print(f"| {name} | {n:,} | " + " | ".join(cells) + " |", flush=True)
    print(f"\nslowest: {worst:.1f} s (target 5 s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
