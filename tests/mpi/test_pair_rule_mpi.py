"""The owned-ghost rule (`core.pair_rule`, issue 31 lever 2): each pair with a ghost evaluated on one rank.

References: the pair count of the same box on one rank (an exact integer: every pair within r_cut once),
and the rates of the rule of both sides (the same sums in another order: equal to rounding, 1e-12).
"""

import numpy as np
import pytest
from mpi4py import MPI

from sphve.core.neighbours import count_pairs
from sphve.core.simulation import Simulation
from sphve.scene import load_scene, scene_data

#: A jittered Oldroyd-B box, 20 x 12 x 12 particles, periodic in every direction (split along x on 2 ranks).
BOX = {"domain": {"size": [1.0, 0.6, 0.6], "dx": 0.05, "jitter": 0.2},
       "fluid": {"eta": 1.0, "beta": 0.5, "relaxation_time": 0.5, "c_s": 10.0}, "time": {"t_end": 1.0}}


def _pairs(sim):
    halo, _, keys = sim.ghosts([], [])
    cols = sim.columns(halo, keys)
    return sim.decomp.sum_int(int(count_pairs(cols.table, cols.pos, sim.r_cut))), cols.table.once


def _rates(sim):
    sim.evaluate_rates()
    return {k: sim.p[k].copy() for k in ("d", "a", "cdot")}


@pytest.mark.mpi(min_size=2)
def test_each_pair_once_across_ranks():
    """On all ranks the rule counts every pair exactly once: the one-rank count, fewer than both sides."""
    sc = load_scene(BOX)
    par = Simulation(sc, MPI.COMM_WORLD)
    assert par.once is not None
    once, rule = _pairs(par)
    assert rule
    serial, _ = _pairs(Simulation(sc, MPI.COMM_SELF))
    par.once = None  # the rule of both sides: every owned-ghost pair on each rank that holds it
    both, rule = _pairs(par)
    assert not rule
    assert once == serial, (once, serial)
    assert both > once * 1.05, (both, once)


@pytest.mark.mpi(min_size=2)
def test_rates_equal_to_both_sides():
    """Density, acceleration and dc/dt under the rule equal those of both sides, row by row, to rounding."""
    sc = load_scene(BOX)
    one = Simulation(sc, MPI.COMM_WORLD)
    two = Simulation(sc, MPI.COMM_WORLD)
    two.once = None
    for sim in (one, two):
        sim.p["v"][:] = np.sin(2 * np.pi * sim.p["x"][:, [2, 0, 1]])  # a flow with every gradient
    a, b = _rates(one), _rates(two)
    for k in a:
        err = np.abs(a[k] - b[k]).max() / np.abs(b[k]).max()
        assert MPI.COMM_WORLD.allreduce(err, op=MPI.MAX) <= 1e-12, (k, err)


@pytest.mark.mpi(min_size=2)
def test_misaligned_grids_and_shear_keep_both_sides():
    """Edges off the global cell grid, or a Lees-Edwards image, leave the rule off (it would miss pairs)."""
    sim = Simulation(load_scene(BOX), MPI.COMM_WORLD)
    edges = [e.copy() for e in sim.decomp.edges]
    split = int(np.argmax(sim.decomp.dims))
    edges[split][1] += 0.37 * float(sim.grid.size[split])
    sim.set_edges(edges)
    assert sim.once is None
    shear = scene_data("bulk-shear-newtonian")
    shear["domain"]["dx"] = 0.05
    assert Simulation(load_scene(shear), MPI.COMM_WORLD).once is None
