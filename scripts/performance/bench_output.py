"""Write bandwidth of a particle frame and of a checkpoint next to the step time (docs/output.md).

    . scripts/mpi-env.sh && NUMBA_NUM_THREADS=1 \
        mpiexec.openmpi -n 2 .venv/bin/python scripts/performance/bench_output.py --n 100 --frames 3

builds the periodic Oldroyd-B box of `sphve bench` at n^3 particles (n = 100: 10^6), takes a warm-up
step and --steps timed steps, then writes --frames frames (all elements, float64; then float32
positions only) and --frames checkpoints into a temporary folder, each timed on the slowest rank
(barrier to barrier, the id-order exchange, the collective mpio write, the rename and the index rewrite
included). Prints one JSON line.
"""

import argparse
import json
import os
import shutil
import statistics
import tempfile
import time

from mpi4py import MPI


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=100, help="particles per side (default 100: 10^6 particles)")
    ap.add_argument("--steps", type=int, default=3, help="timed steps (default 3)")
    ap.add_argument("--frames", type=int, default=3, help="frames and checkpoints written (default 3)")
    ap.add_argument("--dir", default=None, help="folder for the files (default: a temporary one in /tmp)")
    args = ap.parse_args()
    from sphve.run import smoke

    args.n, args.steps, args.frames = smoke.own_sizes(n=(args.n, 12), steps=(args.steps, 1),
                                                      frames=(args.frames, 1)).values()
    from sphve.core.simulation import Simulation
    from sphve.io.checkpoint import write_checkpoint
    from sphve.io.h5md import H5MDFile, parallel_hdf5_available
    from sphve.run.bench import _scene
    from sphve.run.runner import output_meta, particle_fields
    from sphve.scene import scene_to_dict

    comm = MPI.COMM_WORLD
    sim = Simulation(_scene("oldroyd-b-box", args.n), comm)
    dec = sim.decomp
    sim.step()  # compile / load the kernels

    def timed(fn):
        dec.barrier()
        t0 = time.perf_counter()
        fn()
        dec.barrier()
        return dec.max(time.perf_counter() - t0)

    step_s = statistics.median(timed(sim.step) for _ in range(args.steps))
    base = comm.bcast(tempfile.mkdtemp(prefix="sphve-bench-out-", dir=args.dir) if dec.rank == 0 else None)
    meta = output_meta(sim)
    full = H5MDFile(os.path.join(base, "full.h5"), dec, meta)
    light = H5MDFile(os.path.join(base, "pos32.h5"), dec, meta, elements=["position"], precision="float32")
    fields = particle_fields(sim)
    frame_s = statistics.median(timed(lambda: full.write_frame(sim.step_count, sim.t, fields))
                                for _ in range(args.frames))
    light_s = statistics.median(timed(lambda: light.write_frame(sim.step_count, sim.t, fields))
                                for _ in range(args.frames))
    scene = scene_to_dict(sim.scene)
    ck = os.path.join(base, "checkpoint.h5")
    ck_s = statistics.median(timed(lambda: write_checkpoint(sim, ck, "bench", scene))
                             for _ in range(args.frames))
    if dec.rank == 0:
        frame_bytes = os.path.getsize(os.path.join(base, "full.frames", "frame-000000.h5"))
        light_bytes = os.path.getsize(os.path.join(base, "pos32.frames", "frame-000000.h5"))
        ck_bytes = os.path.getsize(ck)
        print(json.dumps({
            "n_particles": meta.n_total, "ranks": dec.size, "parallel_hdf5": parallel_hdf5_available(),
            "step_s": step_s,
            "frame_s": frame_s, "frame_bytes": frame_bytes, "frame_MB_per_s": frame_bytes / frame_s / 1e6,
            "frame_per_step": frame_s / step_s,
            "pos32_frame_s": light_s, "pos32_frame_bytes": light_bytes,
            "checkpoint_s": ck_s, "checkpoint_bytes": ck_bytes, "checkpoint_MB_per_s": ck_bytes / ck_s / 1e6,
            "folder": base}))
        shutil.rmtree(base)


if __name__ == "__main__":
    main()
