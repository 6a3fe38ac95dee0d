"""An N-rank run writes the same H5MD content as a 1-rank run (rows matched by the id element)."""

import h5py
import numpy as np
import pytest
from mpi4py import MPI

from sphve.io.h5md import parallel_hdf5_available, read_frame
from sphve.runner import run_scene
from sphve.scene import load_scene

SCENE = {"domain": {"size": [0.5, 0.5, 1.0], "dx": 1 / 12},
         "fluid": {"eta": 1.0, "beta": 0.5, "relaxation_time": 0.2, "c_s": 10.0},
         "walls": {"normal": "z", "velocity_low": [-1, 0, 0], "velocity_high": [1, 0, 0]},
         "time": {"t_end": 1.0, "max_steps": 10}, "output": {"every": 0.005}}


@pytest.mark.mpi(min_size=2)
def test_parallel_output_matches_serial(tmp_path_factory):
    world = MPI.COMM_WORLD
    base = world.bcast(str(tmp_path_factory.mktemp("out")) if world.rank == 0 else None)
    sc = load_scene(SCENE)
    run_scene(sc, world, out_dir=base + "/par", log=False)
    if world.rank == 0:
        run_scene(sc, MPI.COMM_SELF, out_dir=base + "/ser", log=False)
        a = read_frame(base + "/par/sphve.h5", -1)
        b = read_frame(base + "/ser/sphve.h5", -1)
        with h5py.File(base + "/par/sphve.h5", "r") as f:
            io = f["h5md/creator"].attrs["io"]
        # with parallel h5py every rank wrote its rows through the mpio driver (not a gather to rank 0)
        driver = "mpio" if parallel_hdf5_available() else "sec2"
        assert io == f"{driver}, {world.size} rank(s)", io
        assert a["step"] == b["step"] == 10
        assert np.array_equal(a["id"], b["id"]) and np.array_equal(a["species"], b["species"])
        for k in ("position", "velocity"):
            assert np.max(np.abs(a[k] - b[k])) <= 1e-10 * np.max(np.abs(b[k]))
    world.Barrier()


@pytest.mark.mpi(min_size=2)
def test_sphere_observables_written_in_parallel(tmp_path_factory):
    """The sphere table (position, velocity, angular velocity, orientation, force, torque) of a 2-rank run
    equals the 1-rank run's, frame by frame."""
    from sphve.io.h5md import read_spheres

    world = MPI.COMM_WORLD
    base = world.bcast(str(tmp_path_factory.mktemp("sph")) if world.rank == 0 else None)
    sc = load_scene({"domain": {"size": [3.0, 3.0, 3.0], "dx": 0.25}, "fluid": {"eta": 1.0, "c_s": 10.0},
                     "walls": {"normal": "z", "velocity_low": [-1, 0, 0], "velocity_high": [1, 0, 0]},
                     "spheres": [{"centre": [1.5, 1.5, 1.5], "radius": 0.6}],
                     "time": {"t_end": 1.0, "max_steps": 6}, "output": {"every": 0.005}})
    run_scene(sc, world, out_dir=base + "/par", log=False)
    if world.rank == 0:
        run_scene(sc, MPI.COMM_SELF, out_dir=base + "/ser", log=False)
        a, b = read_spheres(base + "/par/sphve.h5"), read_spheres(base + "/ser/sphve.h5")
        assert a["position"].shape == (len(a["time"]), 1, 3) and len(a["time"]) >= 2
        assert np.array_equal(a["step"], b["step"])
        for k in ("position", "velocity", "angular_velocity", "orientation", "force", "torque"):
            scale = max(np.max(np.abs(b[k])), 1e-300)
            assert np.max(np.abs(a[k] - b[k])) <= 1e-10 * scale, k
        assert np.abs(a["angular_velocity"][-1, 0, 1]) > 0  # the shear turned it
    world.Barrier()
