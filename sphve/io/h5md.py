"""H5MD trajectory writer: /h5md metadata and /particles/all/<element>/{value,step,time}.

With an MPI-enabled h5py and several ranks, every rank writes its own rows through the `mpio`
driver; otherwise rows are gathered to rank 0, which writes alone. Row order is arbitrary across
snapshots and rank counts; the `id` element gives each row's global particle id.
"""

import json

import h5py
import numpy as np

from .. import __version__
from ..scene.load import json_safe

H5MD_VERSION = (1, 1)


def parallel_hdf5_available():
    """True when h5py was built against parallel HDF5 (the `mpio` driver works)."""
    return bool(h5py.get_config().mpi)


class H5MDWriter:
    """Appends snapshots of the owned particles of every rank to one H5MD file."""

    # element name -> (state key, trailing shape, dtype)
    ELEMENTS = {
        "position": ("x", (3,), np.float64),
        "velocity": ("v", (3,), np.float64),
        "id": ("gid", (), np.int64),
        "species": ("kind", (), np.int8),
        "body": ("body", (), np.int32),
        "density": ("rho", (), np.float64),
        "conformation": ("c", (6,), np.float64),
    }

    #: Per-sphere observables (replicated rigid-body state): name -> trailing shape.
    SPHERE_OBSERVABLES = {"position": (3,), "velocity": (3,), "angular_velocity": (3,), "orientation": (4,),
                          "force": (3,), "torque": (3,)}

    def __init__(self, path, decomp, n_total, box_lo, box_hi, periodic, scene_dict, polymer, n_spheres=0,
                 model=None):
        self.model = model or {}
        self.decomp = decomp
        self.n_spheres = n_spheres
        self.n_total = n_total
        self.parallel = parallel_hdf5_available() and decomp.size > 1
        self.root = decomp.rank == 0
        self.names = [k for k in self.ELEMENTS if polymer or k != "conformation"]
        self.file = None
        if self.parallel:
            self.file = h5py.File(path, "w", driver="mpio", comm=decomp.comm)
        elif self.root:
            self.file = h5py.File(path, "w")
        if self.file is not None:
            self._create(box_lo, box_hi, periodic, scene_dict)
        self.frames = 0

    def _create(self, lo, hi, periodic, scene_dict):
        f = self.file
        h = f.create_group("h5md")
        h.attrs["version"] = np.array(H5MD_VERSION, dtype=np.int32)
        h.create_group("author").attrs["name"] = "sphve user"
        cr = h.create_group("creator")
        cr.attrs["name"] = "sphve"
        cr.attrs["version"] = __version__
        # how the rows were written: the HDF5 driver of this file and the rank count (provenance)
        cr.attrs["io"] = f"{f.driver}, {self.decomp.size} rank(s)"
        part = f.create_group("particles/all")
        box = part.create_group("box")
        box.attrs["dimension"] = 3
        box.attrs["boundary"] = np.array(["periodic" if p else "none" for p in periodic], dtype="S8")
        box.create_dataset("edges", data=np.asarray(hi) - np.asarray(lo))
        box.create_dataset("offset", data=np.asarray(lo))
        for name in self.names:
            _, shape, dtype = self.ELEMENTS[name]
            g = part.create_group(name)
            g.create_dataset("value", shape=(0, self.n_total) + shape, maxshape=(None, self.n_total) + shape,
                             dtype=dtype, chunks=(1, min(self.n_total, 65536)) + shape)
            g.create_dataset("step", shape=(0,), maxshape=(None,), dtype=np.int64)
            g.create_dataset("time", shape=(0,), maxshape=(None,), dtype=np.float64)
        if self.n_spheres:
            obs = f.create_group("observables/spheres")
            obs.attrs["description"] = ("rigid-body state of each sphere (rows: sphere index); force and "
                                        "torque "
                                        "are the SPH sums of PoF18 Eq. 7, without the external force")
            for name, shape in self.SPHERE_OBSERVABLES.items():
                g = obs.create_group(name)
                g.create_dataset("value", shape=(0, self.n_spheres) + shape,
                                 maxshape=(None, self.n_spheres) + shape, dtype=np.float64)
                g.create_dataset("step", shape=(0,), maxshape=(None,), dtype=np.int64)
                g.create_dataset("time", shape=(0,), maxshape=(None,), dtype=np.float64)
        par = f.create_group("parameters")
        par.attrs["scene_json"] = json.dumps(json_safe(scene_dict), allow_nan=False)  # strict JSON
        # the resolved model keys, one attribute each (e.g. "fluid.boundary_viscous_form" = "morris")
        for key, value in self.model.items():
            par.attrs[key] = value  # a float attribute may be inf (HDF5 stores IEEE floats)

    def write(self, step, time, fields, spheres=None):
        """Append one snapshot; `fields` maps state keys to this rank's owned arrays (collective).

        `spheres` maps the SPHERE_OBSERVABLES names to (n_spheres, k) arrays, identical on every rank.
        """
        if self.n_spheres and self.file is not None:
            self._write_spheres(step, time, spheres)
        order = np.argsort(fields["gid"], kind="stable")
        rows = {name: np.ascontiguousarray(fields[self.ELEMENTS[name][0]][order]) for name in self.names}
        k = self.frames
        if self.parallel:
            off, total = self.decomp.offsets(len(order))
            for name in self.names:
                g = self.file["particles/all"][name]
                for ds in ("value", "step", "time"):
                    g[ds].resize(k + 1, axis=0)
                g["value"][k, off:off + len(order)] = rows[name]
                if self.root:
                    g["step"][k] = step
                    g["time"][k] = time
        else:
            full = {name: self.decomp.gather_rows(rows[name]) for name in self.names}
            if self.root:
                for name in self.names:
                    g = self.file["particles/all"][name]
                    for ds in ("value", "step", "time"):
                        g[ds].resize(k + 1, axis=0)
                    g["value"][k] = full[name]
                    g["step"][k] = step
                    g["time"][k] = time
        self.frames += 1

    def _write_spheres(self, step, time, spheres):
        """Append the sphere observables (resize on every rank of the file, data from rank 0 only)."""
        k = self.frames
        for name in self.SPHERE_OBSERVABLES:
            g = self.file["observables/spheres"][name]
            for ds in ("value", "step", "time"):
                g[ds].resize(k + 1, axis=0)
            if self.root:
                g["value"][k] = spheres[name]
                g["step"][k] = step
                g["time"][k] = time

    def close(self):
        """Close the file (collective in parallel mode)."""
        if self.file is not None:
            self.file.close()
            self.file = None


def read_frame(path, frame=-1, elements=("position", "velocity", "id", "species")):
    """One snapshot of an H5MD file written by sphve, rows sorted by particle id (for post-processing)."""
    with h5py.File(path, "r") as f:
        part = f["particles/all"]
        out = {name: part[name]["value"][frame] for name in elements if name in part}
        out["time"] = float(part["position"]["time"][frame])
        out["step"] = int(part["position"]["step"][frame])
    order = np.argsort(out["id"])
    for name in elements:
        if name in out:
            out[name] = out[name][order]
    return out


def read_spheres(path):
    """Every snapshot of the sphere observables: {name: (frames, n_spheres, k)} plus "time" and "step"."""
    with h5py.File(path, "r") as f:
        if "observables/spheres" not in f:
            return {}
        obs = f["observables/spheres"]
        out = {name: obs[name]["value"][()] for name in obs}
        out["time"] = obs["position"]["time"][()]
        out["step"] = obs["position"]["step"][()]
    return out
