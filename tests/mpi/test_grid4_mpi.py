"""A 2 x 2 process grid (4 ranks, run oversubscribed by `make test`) gives the 1-rank result to 1e-10: an
Oldroyd-B Couette cell with a free sphere across all four subdomains, 50 steps. And a migration in which
only two of the four ranks exchange rows (it deadlocked while a rank with nothing to move skipped the
collective Alltoallv)."""

import numpy as np
import pytest
from mpi4py import MPI

from decomposition import Decomposition, migrate
from sphve.core.simulation import Simulation
from sphve.core.state import FLUID
from sphve.scene import load_scene

SCENE = {"domain": {"size": [1.0, 1.0, 1.0], "dx": 1 / 12, "jitter": 0.1, "dims": [2, 2, 1]},
         "fluid": {"eta": 1.0, "beta": 0.5, "relaxation_time": 0.2, "c_s": 10.0},
         "walls": {"normal": "z", "velocity_low": [-1, 0, 0], "velocity_high": [1, 0, 0]},
         "spheres": [{"centre": [0.5, 0.5, 0.5], "radius": 0.2}],
         "time": {"t_end": 1.0}}


def _run(comm, steps=50):
    dims = "[2, 2, 1]" if comm.Get_size() == 4 else "[1, 1, 1]"
    sim = Simulation(load_scene(SCENE, [f"domain.dims={dims}"]), comm)
    for _ in range(steps):
        sim.step()
    return sim


@pytest.mark.mpi(min_size=4)
def test_two_by_two_grid_matches_one_rank(gather):
    world = MPI.COMM_WORLD
    par_sim = _run(world)
    assert tuple(par_sim.decomp.dims) == (2, 2, 1)
    par = gather(par_sim, ["x", "v", "c", "kind"])
    ser_sim = _run(MPI.COMM_SELF)
    ser = gather(ser_sim, ["x", "v", "c", "kind"])
    assert np.array_equal(par["gid"], ser["gid"])
    for k in ("x", "v", "c"):
        err = np.max(np.abs(par[k] - ser[k])) / np.max(np.abs(ser[k]))
        assert err <= 1e-10, (k, err)
    for k in ("velocity", "omega"):
        a, b = getattr(par_sim.spheres, k), getattr(ser_sim.spheres, k)
        assert np.max(np.abs(a - b)) <= 1e-10 * max(np.max(np.abs(b)), 1e-300), k
    fluid = par["kind"] == FLUID
    assert np.abs(par["v"][fluid, 0]).max() > 0.05 and np.abs(par_sim.spheres.omega).max() > 0


@pytest.mark.mpi(min_size=4)
def test_migration_where_only_two_ranks_exchange():
    world = MPI.COMM_WORLD
    dec = Decomposition(world, [0, 0, 0], [1, 1, 1], (True, True, True), 0.1, dims=(4, 1, 1))
    centre = 0.5 * (dec.sub_lo + dec.sub_hi)
    x = np.array([centre, centre])
    if dec.coords[0] in (0, 1):  # slabs 0 and 1 swap one particle each; 2 and 3 keep theirs
        x[1, 0] += (dec.sub_hi[0] - dec.sub_lo[0]) * (1 if dec.coords[0] == 0 else -1)
    gid = np.array([10 * dec.rank, 10 * dec.rank + 1])
    out = migrate(dec, {"x": x, "gid": gid})
    assert len(out["x"]) == 2 and np.all(dec.owner(out["x"]) == dec.rank)
    assert dec.sum_int(len(out["x"])) == 8
