"""H5MD output that survives a kill at any moment.

The file a user opens (``sphve.h5``) is a small H5MD *index*: its particle elements and observables are
virtual datasets over *segment* files in ``sphve.frames/`` (one file per particle frame, one per flushed
block of observable rows). Every segment is written under a temporary name and renamed into place when
complete, and the index is rewritten to a temporary name and renamed after each new segment, so a kill
(SIGKILL, a crashed rank, a full batch limit) at any moment, also during a metadata update, leaves an index
that opens and holds every frame completed before it (os.replace is atomic on POSIX file systems).

The per-body writer's rows (sphere state, wall forces, diagnostics) go to their own file of observables
(``bodies.h5``), on their own cadence: trajectory readers such as MDAnalysis pair the observables of a
particle file with its frames row by row, so a particle file holds no observables.

Particle frames are written in parallel through h5py's ``mpio`` driver where h5py has MPI (every rank at
its Exscan offset), else gathered to rank 0. Rows are in global-id order in every frame (the ranks first
exchange rows in blocks of id), so row i is the same particle in every frame and for every rank count,
as trajectory readers (MDAnalysis, ParaView) assume; the ``id`` element still names each row.
"""

import json
import os
import warnings

import h5py
import numpy as np

from decomposition import exchange_rows

from .. import __version__
from ..scene.load import json_safe
from ..scene.schema import OUTPUT_ELEMENTS
from .xdmf import write_sidecar

H5MD_VERSION = (1, 1)
#: Particle elements: name -> (state key, trailing shape, dtype, float: stored as the writer's precision).
ELEMENTS = {
    "position": ("x", (3,), np.float64, True),
    "velocity": ("v", (3,), np.float64, True),
    "id": ("gid", (), np.int64, False),
    "species": ("kind", (), np.int8, False),
    "body": ("body", (), np.int32, False),
    "density": ("rho", (), np.float64, True),
    "conformation": ("c", (6,), np.float64, True),
    "conformation_trace": ("trc", (), np.float64, True),
}
POLYMER_ELEMENTS = ("conformation", "conformation_trace")
assert tuple(ELEMENTS) == OUTPUT_ELEMENTS, "the scene's output.fields names must be the writer's elements"
PRECISIONS = {"float64": np.float64, "float32": np.float32}
#: Per-sphere observables (replicated rigid-body state): name -> trailing shape.
SPHERE_OBSERVABLES = {"position": (3,), "velocity": (3,), "angular_velocity": (3,), "orientation": (4,),
                      "force": (3,), "torque": (3,)}
#: The stress tensor's parts in the per-body rows of a Lees-Edwards scene (`Simulation.stress`), each 3x3:
#: sigma_ab with a the plane's normal and b the force's direction (sigma_zx is the shear stress).
STRESS_PARTS = ("kinetic", "pressure", "viscous", "polymer", "lubrication", "repulsion", "total", "stresslet",
                "particle")


def parallel_hdf5_available():
    """True when h5py was built against parallel HDF5 (the `mpio` driver works)."""
    return bool(h5py.get_config().mpi)


def segment_dir(path):
    """The folder of a file's segments: ``out/sphve.h5`` -> ``out/sphve.frames``."""
    return os.path.splitext(path)[0] + ".frames"


def _replace_atomically(write, path):
    """Call ``write(tmp)`` for a temporary name beside ``path``, then rename it onto ``path``."""
    tmp = path + ".tmp"
    write(tmp)
    os.replace(tmp, path)


_warned_serial = False


def warn_serial_once(size):
    """One warning per process when several ranks must gather their rows to rank 0 (no parallel h5py)."""
    global _warned_serial
    if size > 1 and not parallel_hdf5_available() and not _warned_serial:
        _warned_serial = True
        warnings.warn("h5py has no MPI (parallel HDF5): particle output is gathered to rank 0 and written "
                      "serially", RuntimeWarning, stacklevel=3)


def id_ordered_rows(decomp, fields):
    """This rank's block of rows in global-id order: rank r gets the ids in [r G/size, (r+1) G/size), G the
    id range; returns (rows sorted by id, offset of the block, global row count)."""
    gid = fields["gid"]
    g = decomp.max_int(int(gid.max()) if len(gid) else -1) + 1
    dest = (gid * decomp.size) // max(g, 1)
    rows = exchange_rows(decomp, fields, dest)
    order = np.argsort(rows["gid"], kind="stable")
    rows = {k: np.ascontiguousarray(a[order]) for k, a in rows.items()}
    off, total = decomp.offsets(len(order))
    return rows, off, total


class OutputMeta:
    """What the index of an output file states besides its frames: box, periodicity, scene, model keys."""

    def __init__(self, box_lo, box_hi, periodic, scene_dict, model, n_total, n_spheres=0, n_wall_bodies=0,
                 polymer=False, stress=False):
        self.box_lo = np.asarray(box_lo, dtype=np.float64)
        self.box_hi = np.asarray(box_hi, dtype=np.float64)
        self.periodic = tuple(bool(p) for p in periodic)
        self.scene_dict = scene_dict
        self.model = dict(model or {})
        self.n_total = int(n_total)
        self.n_spheres = int(n_spheres)
        self.n_wall_bodies = int(n_wall_bodies)
        self.polymer = bool(polymer)
        self.stress = bool(stress)  # Lees-Edwards scenes: the stress tensor by parts

    def observables(self):
        """The observables of the light per-body writer: path -> trailing shape."""
        obs = {}
        if self.n_spheres:
            obs.update({f"spheres/{k}": (self.n_spheres,) + s for k, s in SPHERE_OBSERVABLES.items()})
        if self.n_wall_bodies:
            obs["walls/force"] = (self.n_wall_bodies, 3)
        obs.update({"kinetic_energy": (), "max_density_error": (), "dt": ()})
        if self.polymer:
            obs["min_conformation_eigenvalue"] = ()
        if self.stress:
            obs.update({f"stress/{k}": (3, 3) for k in STRESS_PARTS})
        return obs


class H5MDFile:
    """One H5MD output file: particle frames (collective) and observable rows (rank 0), each appended as a
    segment, with the index rewritten atomically after each.

    ``elements`` are the particle elements this file stores (a selection of `ELEMENTS`), ``precision`` the
    dtype of its float elements. ``resume_step``: continue an existing file of a restarted run, keeping
    the frames and observable rows up to that step (those after it are written again by the run).
    """

    def __init__(self, path, decomp, meta, elements=None, precision="float64", resume_step=None,
                 particles=True):
        self.path, self.decomp, self.meta = path, decomp, meta
        self.root = decomp.rank == 0
        self.parallel = parallel_hdf5_available() and decomp.size > 1
        names = []
        if particles:  # else a file of observables only (the per-body writer's)
            warn_serial_once(decomp.size)
            names = list(elements) if elements else list(ELEMENTS)
            if not meta.polymer:
                names = [n for n in names if n not in POLYMER_ELEMENTS]
            if "id" not in names:
                names.append("id")  # every frame names its rows
        self.names = names
        self.float_dtype = PRECISIONS[precision]
        self.segdir = segment_dir(path)
        self.frames = []  # (segment file name, step, time), rank 0
        self.obs_segments = []  # (segment file name, rows used), rank 0
        self.obs_steps, self.obs_times = [], []
        self._buffer = []  # observable rows not yet in a segment: (step, time, {path: value})
        if self.root:
            os.makedirs(self.segdir, exist_ok=True)
            if resume_step is not None and os.path.exists(path):
                self._resume(resume_step)
        decomp.barrier()

    # --- particle frames --------------------------------------------------------------------------------
    def dtype(self, name):
        _, _, dtype, is_float = ELEMENTS[name]
        return self.float_dtype if is_float else dtype

    def write_frame(self, step, time, fields):
        """Append one frame of this rank's owned rows; ``fields`` maps state keys to arrays (collective)."""
        keys = [ELEMENTS[n][0] for n in self.names]
        rows, off, total = id_ordered_rows(self.decomp, {k: fields[k] for k in keys})
        k = len(self.frames) if self.root else None
        k = self.decomp.comm.bcast(k, root=0)
        name = f"frame-{k:06d}.h5"
        final = os.path.join(self.segdir, name)
        tmp = final + ".tmp"
        attrs = {"step": step, "time": time}
        if self.parallel:
            with h5py.File(tmp, "w", driver="mpio", comm=self.decomp.comm) as f:
                for n in self.names:
                    a = rows[ELEMENTS[n][0]]
                    ds = f.create_dataset(n, shape=(total,) + a.shape[1:], dtype=self.dtype(n))
                    with ds.collective:
                        ds[off:off + len(a)] = a.astype(self.dtype(n), copy=False)
                f.attrs.update(attrs)
        else:
            full = {n: self.decomp.gather_rows(rows[ELEMENTS[n][0]]) for n in self.names}
            if self.root:
                with h5py.File(tmp, "w") as f:
                    for n in self.names:
                        f.create_dataset(n, data=full[n].astype(self.dtype(n), copy=False))
                    f.attrs.update(attrs)
        self.decomp.barrier()  # every rank has closed the frame file
        if self.root:
            os.replace(tmp, final)
            self.frames.append((name, int(step), float(time)))
            self._flush_buffer()
            self._write_index()

    # --- observables (rank 0; the values are identical on every rank) ------------------------------------
    def add_observables(self, step, time, values, flush_rows=1000):
        """Buffer one row of observables (``values``: path -> array of the shape `OutputMeta.observables`
        gives); a segment is written when ``flush_rows`` are buffered, and at every frame and `flush`."""
        if not self.root:
            return
        self._buffer.append((int(step), float(time), {k: np.array(v, dtype=np.float64)  # a copy
                                                        for k, v in values.items()}))
        if len(self._buffer) >= flush_rows:
            self.flush()

    def flush(self):
        """Write the buffered observable rows as a segment and rewrite the index (rank 0; a no-op if none)."""
        if self.root and self._buffer:
            self._flush_buffer()
            self._write_index()

    def _flush_buffer(self):
        if not self._buffer:
            return
        name = f"observables-{len(self.obs_segments):06d}.h5"
        rows = self._buffer
        self._buffer = []

        def write(tmp):
            with h5py.File(tmp, "w") as f:
                f.create_dataset("step", data=np.array([r[0] for r in rows], dtype=np.int64))
                f.create_dataset("time", data=np.array([r[1] for r in rows], dtype=np.float64))
                for key in self.meta.observables():
                    f.create_dataset(key, data=np.stack([r[2][key] for r in rows]))

        _replace_atomically(write, os.path.join(self.segdir, name))
        self.obs_segments.append((name, len(rows)))
        self.obs_steps += [r[0] for r in rows]
        self.obs_times += [r[1] for r in rows]

    # --- the index ---------------------------------------------------------------------------------------
    def _write_index(self):
        _replace_atomically(self._index, self.path)
        if self.frames:
            write_sidecar(self.path, os.path.basename(self.segdir), self.frames, self.meta.n_total,
                          {n: np.dtype(self.dtype(n)) for n in self.names})

    def _index(self, target):
        meta = self.meta
        rel = os.path.basename(self.segdir)
        steps = np.array([s for _, s, _ in self.frames], dtype=np.int64)
        times = np.array([t for _, _, t in self.frames], dtype=np.float64)
        with h5py.File(target, "w", libver=("v110", "latest")) as f:
            h = f.create_group("h5md")
            h.attrs["version"] = np.array(H5MD_VERSION, dtype=np.int32)
            h.create_group("author").attrs["name"] = "sphve user"
            cr = h.create_group("creator")
            cr.attrs["name"] = "sphve"
            cr.attrs["version"] = __version__
            # provenance: how the frames were written (HDF5 driver, rank count)
            cr.attrs["io"] = f"{'mpio' if self.parallel else 'sec2'}, {self.decomp.size} rank(s)"
            if self.names:
                self._index_particles(f, rel, steps, times)
            if self.obs_segments:
                self._index_observables(f, rel)
            par = f.create_group("parameters")
            par.attrs["scene_json"] = json.dumps(json_safe(meta.scene_dict), allow_nan=False)
            for key, value in meta.model.items():  # the resolved model keys, one attribute each
                par.attrs[key] = value
            seg = par.create_group("sphve_segments")  # the bookkeeping a restarted run resumes from
            seg.attrs["description"] = ("segment files of this index (particle frames; observable blocks "
                                        "and the rows of each used): a restart keeps those up to its step")
            seg.create_dataset("frames", data=np.array([s for s, _, _ in self.frames], dtype="S32"))
            seg.create_dataset("observables", data=np.array([s for s, _ in self.obs_segments], dtype="S32"))
            seg.create_dataset("observable_rows", data=np.array([r for _, r in self.obs_segments],
                                                                dtype=np.int64))

    def _index_particles(self, f, rel, steps, times):
        meta, nf = self.meta, len(self.frames)
        part = f.create_group("particles/all")
        box = part.create_group("box")
        box.attrs["dimension"] = 3
        box.attrs["boundary"] = np.array(["periodic" if p else "none" for p in meta.periodic], dtype="S8")
        # the edges as a time-dependent element (value/step/time): MDAnalysis reads only that form
        edges = part.create_group("box/edges")
        edges.create_dataset("value", data=np.tile(meta.box_hi - meta.box_lo, (nf, 1)))
        edges.create_dataset("step", data=steps)
        edges.create_dataset("time", data=times)
        box.create_dataset("offset", data=meta.box_lo)
        for n in self.names:
            shape = (meta.n_total,) + ELEMENTS[n][1]
            g = part.create_group(n)
            if nf == 0:
                g.create_dataset("value", shape=(0,) + shape, dtype=self.dtype(n))
            else:
                layout = h5py.VirtualLayout(shape=(nf,) + shape, dtype=self.dtype(n))
                for k, (seg, _, _) in enumerate(self.frames):
                    layout[k] = h5py.VirtualSource(f"{rel}/{seg}", n, shape=shape)
                g.create_virtual_dataset("value", layout)
            g.create_dataset("step", data=steps)
            g.create_dataset("time", data=times)

    def _index_observables(self, f, rel):
        obs = f.create_group("observables")
        obs.attrs["description"] = ("light per-body writer: rigid-body state of each sphere (force and "
                                    "torque are the SPH sums of PoF18 Eq. 7, without the external force), "
                                    "the force the fluid exerts on each wall plane, global diagnostics")
        nrow = sum(r for _, r in self.obs_segments)
        steps = np.array(self.obs_steps, dtype=np.int64)
        times = np.array(self.obs_times, dtype=np.float64)
        for key, shape in self.meta.observables().items():
            layout = h5py.VirtualLayout(shape=(nrow,) + shape, dtype=np.float64)
            start = 0
            for seg, rows in self.obs_segments:
                layout[start:start + rows] = h5py.VirtualSource(f"{rel}/{seg}", key, shape=(rows,) + shape)
                start += rows
            g = obs.create_group(key)
            g.create_virtual_dataset("value", layout)
            g.create_dataset("step", data=steps)
            g.create_dataset("time", data=times)

    def _resume(self, step):
        """Take over the segments of an existing index up to ``step`` (a restarted run appends after it)."""
        with h5py.File(self.path, "r") as f:
            seg = f["parameters/sphve_segments"]
            frames = [s.decode() for s in seg["frames"][()]]
            obs = [s.decode() for s in seg["observables"][()]]
            used = seg["observable_rows"][()]
            part = f.get("particles/all/id")
            fsteps = part["step"][()] if part is not None else []
            ftimes = part["time"][()] if part is not None else []
        self.frames = [(n, int(s), float(t)) for n, s, t in zip(frames, fsteps, ftimes, strict=True)
                       if s <= step]
        for name, rows in zip(obs, used, strict=True):
            with h5py.File(os.path.join(self.segdir, name), "r") as g:
                st, tt = g["step"][:rows], g["time"][:rows]
            keep = int(np.count_nonzero(st <= step))
            if keep:
                self.obs_segments.append((name, keep))
                self.obs_steps += [int(s) for s in st[:keep]]
                self.obs_times += [float(t) for t in tt[:keep]]
            if keep < rows:
                break
        # segments after the last kept one are rewritten under their index by the continued run
        for k, (name, _) in enumerate(self.obs_segments):
            if name != f"observables-{k:06d}.h5":
                raise RuntimeError(f"{self.path}: observable segments out of order ({name})")

    def close(self):
        """Write what is buffered (collective only in the sense that every rank calls it)."""
        self.flush()


def read_frame(path, frame=-1, elements=("position", "velocity", "id", "species")):
    """One frame of an H5MD file written by sphve, rows in id order (for post-processing)."""
    with h5py.File(path, "r") as f:
        part = f["particles/all"]
        out = {name: part[name]["value"][frame] for name in elements if name in part}
        out["time"] = float(part["id"]["time"][frame])
        out["step"] = int(part["id"]["step"][frame])
    order = np.argsort(out["id"], kind="stable")
    for name in elements:
        if name in out:
            out[name] = out[name][order]
    return out


def read_observables(path):
    """Every row of the observables: {path: (rows, ...)} plus "time" and "step"; {} without any."""
    with h5py.File(path, "r") as f:
        if "observables" not in f:
            return {}
        out = {}

        def visit(name, obj):
            if isinstance(obj, h5py.Group) and "value" in obj:
                out[name] = obj["value"][()]
                out.setdefault("time", obj["time"][()])
                out.setdefault("step", obj["step"][()])

        f["observables"].visititems(visit)
    return out


def read_spheres(path):
    """The sphere observables: {name: (rows, n_spheres, k)} plus "time" and "step"; {} without spheres."""
    obs = read_observables(path)
    out = {k.split("/", 1)[1]: v for k, v in obs.items() if k.startswith("spheres/")}
    if out:
        out["time"], out["step"] = obs["time"], obs["step"]
    return out
