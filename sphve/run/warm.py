"""`sphve warm`: compile every kernel the built-in scenes use into the kernel cache, so that the first run
of any of them starts stepping within seconds instead of compiling for half a minute.

numba compiles one specialisation per combination of argument types (polymer or not, walls, spheres,
short-range terms, ...): one step of each built-in scene, run through `run_scene` as `sphve run` does,
compiles all of them. Scenes above ``limit`` particles are skipped: their kernels are those of their
`-small` sibling (same terms, same types; measured: with the small scenes warmed, one step of
rotation-, migration- and pair-paper leaves the cache unchanged), and building them would cost more than
the warming saves.
"""

import os
import tempfile
import time

from mpi4py import MPI

from ..scene import builtin_scenes, load_scene
from .resources import count_particles

#: The largest scene warmed by running it (particles): the paper-size scenes (150,000 and more) are skipped.
LIMIT = 120_000


def cache_files():
    """{path: (size, mtime)} of the kernel cache's index and data files (numba's CACHE_DIR)."""
    import numba

    root = numba.config.CACHE_DIR
    found = {}
    for folder, _, files in os.walk(root or "."):
        for f in files:
            if f.endswith((".nbi", ".nbc")):
                st = os.stat(os.path.join(folder, f))
                found[os.path.join(folder, f)] = (st.st_size, st.st_mtime_ns)
    return found


def warm(names=None, limit=LIMIT, log=print):
    """One step of each named built-in scene (default: all, smallest first, so that the compiling is done
    on cheap scenes) on this process alone; returns {name: (seconds, compiled)} with compiled: whether the
    kernel cache changed (None for a skipped scene)."""
    from .runner import run_scene

    scenes = [load_scene(n, ["time.max_steps=1", "output.bodies_every=0"]) for n in names or builtin_scenes()]
    sized = sorted(((count_particles(s), s.name, s) for s in scenes), key=lambda x: (x[0], x[1]))
    out = {}
    with tempfile.TemporaryDirectory(prefix="sphve-warm-") as tmp:
        for n, name, scene in sized:
            if n > limit:
                out[name] = None
                log(f"warm {name}: skipped ({n:,} particles > {limit:,}; its -small sibling has its kernels)")
                continue
            before = cache_files()
            t0 = time.perf_counter()
            run_scene(scene, MPI.COMM_SELF, out_dir=os.path.join(tmp, name), log=False)
            compiled = cache_files() != before
            out[name] = (time.perf_counter() - t0, compiled)
            log(f"warm {name}: {out[name][0]:.1f} s ({n:,} particles; "
                f"{'compiled kernels' if compiled else 'nothing new to compile'})")
    return out
