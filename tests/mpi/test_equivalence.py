"""Same run on 1 rank and on all ranks of COMM_WORLD agrees particle by particle (issue: decomposition)."""

import numpy as np
import pytest
from mpi4py import MPI

from sphve.core.simulation import Simulation
from sphve.core.state import FLUID
from sphve.scene import load_scene

COUETTE = {"domain": {"size": [0.5, 0.5, 1.0], "dx": 1 / 12, "jitter": 0.1},
           "fluid": {"eta": 1.0, "beta": 0.7, "relaxation_time": 0.2, "c_s": 10.0},
           "walls": {"normal": "z", "velocity_low": [-1, 0, 0], "velocity_high": [1, 0, 0]},
           "time": {"t_end": 1.0}}
POISEUILLE = {"domain": {"size": [0.5, 0.5, 1.0], "dx": 1 / 12, "jitter": 0.1},
              "fluid": {"eta": 1.0, "beta": 0.9, "relaxation_time": 0.5, "c_s": 20.0,
                        "body_force": [8.0, 0, 0]},
              "walls": {"normal": "z"}, "time": {"t_end": 1.0}}


def _run(scene, comm, steps):
    sim = Simulation(scene, comm)
    for _ in range(steps):
        sim.step()
    return sim


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


@pytest.mark.mpi(min_size=2)
@pytest.mark.parametrize("name,scene", [("couette", COUETTE), ("poiseuille", POISEUILLE)])
def test_one_vs_n_ranks_100_steps(name, scene, gather):
    sc = load_scene(scene)
    world = MPI.COMM_WORLD
    par = gather(_run(sc, world, 100), ["x", "v", "c", "kind"])
    ser = gather(_run(sc, MPI.COMM_SELF, 100), ["x", "v", "c", "kind"])
    assert np.array_equal(par["gid"], ser["gid"])
    errs = {k: _rel(par[k], ser[k]) for k in ("x", "v", "c")}
    if world.rank == 0:
        print(f"\n{name}: 1 vs {world.size} ranks after 100 steps, max relative differences {errs}")
    assert max(errs.values()) <= 1e-10, errs
    # The run must have done something to the fluid (the wall particles move at -+1 anyway): the walls
    # dragged it / the body force accelerated it, and its conformation left c = I.
    fluid = par["kind"] == FLUID
    assert np.abs(par["v"][fluid, 0]).max() > 0.05
    assert np.abs(par["c"][fluid] - [1, 0, 0, 1, 0, 1]).max() > 1e-4
