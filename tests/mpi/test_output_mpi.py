"""An N-rank run writes the same H5MD content as a 1-rank run (rows matched by the id element)."""

import numpy as np
import pytest
from mpi4py import MPI

from sphve.io.h5md import read_frame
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
        assert a["step"] == b["step"] == 10
        assert np.array_equal(a["id"], b["id"]) and np.array_equal(a["species"], b["species"])
        for k in ("position", "velocity"):
            assert np.max(np.abs(a[k] - b[k])) <= 1e-10 * np.max(np.abs(b[k]))
    world.Barrier()
