"""Checkpoints: everything a bit-identical continuation needs, in one HDF5 file.

``checkpoint.h5`` holds every particle array of every rank (positions, velocities, c, density, the rates of
the last evaluation, ...) in rank order with each rank's row count, the replicated rigid-body state, the
clock (time, step, dt), and the resolved scene. It is written to a temporary name and renamed into place
when complete, so a crash during a write keeps the previous checkpoint. On the same rank count every rank
takes back its own rows in their order, so the continued run is bit-identical; on another count the rows
are shared out and migrated with their rates (equal to rounding, as runs on different rank counts are).
"""

import json
import os

import h5py
import numpy as np

from .. import __version__
from ..scene.load import json_safe
from .h5md import parallel_hdf5_available

FORMAT = 1
#: Replicated rigid-body state of the spheres (attributes of `bodies.spheres.SphereSet`).
SPHERE_STATE = ("centre", "velocity", "omega", "quat", "force", "torque")


class CheckpointError(ValueError):
    """A checkpoint that cannot be read or used; ``str()`` names the file."""


def write_checkpoint(sim, path, reason, scene_dict, extra=None):
    """Write the state of ``sim`` to ``path`` (collective): a temporary name, then renamed by rank 0."""
    decomp, p = sim.decomp, sim.p
    keys = sorted(p)
    n = len(p["x"])
    off, total = decomp.offsets(n)
    counts = decomp.comm.allgather(n)  # once per checkpoint: off the hot path
    tmp = path + ".tmp"
    attrs = {"format": FORMAT, "sphve_version": __version__, "time": sim.t, "step": sim.step_count,
             "dt": sim.dt, "max_accel": sim.max_accel, "ranks": decomp.size, "threads": sim.threads,
             "dims": np.asarray(decomp.dims, dtype=np.int64), "edges": np.concatenate(decomp.edges),
             "reason": reason,
             "scene_json": json.dumps(json_safe(scene_dict), allow_nan=False),
             "have_rates": bool(sim.have_rates)}
    attrs.update(extra or {})
    parallel = parallel_hdf5_available() and decomp.size > 1
    if parallel:
        with h5py.File(tmp, "w", driver="mpio", comm=decomp.comm) as f:
            _write_common(f, attrs, counts, sim)
            g = f["particles"]
            for k in keys:
                a = np.ascontiguousarray(p[k])
                ds = g.create_dataset(k, shape=(total,) + a.shape[1:], dtype=a.dtype)
                with ds.collective:
                    ds[off:off + n] = a
    else:
        full = {k: decomp.gather_rows(np.ascontiguousarray(p[k])) for k in keys}
        if decomp.rank == 0:
            with h5py.File(tmp, "w") as f:
                _write_common(f, attrs, counts, sim)
                for k in keys:
                    f["particles"].create_dataset(k, data=full[k])
    decomp.barrier()
    if decomp.rank == 0:
        os.replace(tmp, path)
    decomp.barrier()


def _write_common(f, attrs, counts, sim):
    """Attributes, rank counts and sphere state (identical on every rank: collective metadata)."""
    for k, v in attrs.items():
        f.attrs[k] = v
    f.create_dataset("rank_counts", data=np.asarray(counts, dtype=np.int64))
    f.create_group("particles")
    sg = f.create_group("spheres")
    if sim.spheres is not None:
        for name in SPHERE_STATE:
            sg.create_dataset(name, data=getattr(sim.spheres, name))


def read_header(path):
    """The attributes of a checkpoint as a dict, the scene as a dict under "scene"; CheckpointError if the
    file is not a readable sphve checkpoint."""
    if not os.path.isfile(path):
        raise CheckpointError(f"--restart {path}: no such file")
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") != FORMAT or "particles" not in f:
                raise CheckpointError(f"--restart {path}: not a sphve checkpoint (format {FORMAT})")
            head = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
    except OSError as exc:
        raise CheckpointError(f"--restart {path}: cannot read it as HDF5 ({exc})") from None
    head["scene"] = json.loads(head.pop("scene_json"))
    return head


def read_state(path, decomp):
    """This rank's particle rows and the sphere state: (rows dict, spheres dict, same_layout).

    ``same_layout``: the checkpoint was written by as many ranks with the same process grid, so each rank
    got back exactly its own rows in their order, and ``decomp`` takes the subdomain edges they were
    written with (a load balance may have moved them); otherwise the rows are an even share to be migrated.
    """
    with h5py.File(path, "r") as f:
        counts = f["rank_counts"][()]
        same = len(counts) == decomp.size and np.array_equal(f.attrs["dims"], np.asarray(decomp.dims))
        if same:
            if "edges" in f.attrs:
                flat = np.asarray(f.attrs["edges"], dtype=np.float64)
                decomp.set_edges(np.split(flat, np.cumsum([d + 1 for d in decomp.dims])[:-1]))
            lo = int(counts[:decomp.rank].sum())
            hi = lo + int(counts[decomp.rank])
        else:
            total = int(counts.sum())
            lo = total * decomp.rank // decomp.size
            hi = total * (decomp.rank + 1) // decomp.size
        rows = {k: ds[lo:hi] for k, ds in f["particles"].items()}
        spheres = {k: ds[()] for k, ds in f["spheres"].items()}
    return rows, spheres, same
