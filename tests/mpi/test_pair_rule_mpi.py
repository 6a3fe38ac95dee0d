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
    sim.decomp.set_time(sim.t)  # the Lees-Edwards offset of the clock
    halo, _, place = sim.ghosts([], [])
    cols = sim.columns(halo, place)
    return sim.decomp.sum_int(int(count_pairs(cols.table, cols.pos, sim.r_cut))), cols.table.once


def _rates(sim):
    sim.p["v"][:] += 0.3 * np.sin(2 * np.pi * sim.p["x"][:, [2, 0, 1]])  # a flow with every gradient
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
    a, b = _rates(one), _rates(two)
    for k in a:
        err = np.abs(a[k] - b[k]).max() / np.abs(b[k]).max()
        assert MPI.COMM_WORLD.allreduce(err, op=MPI.MAX) <= 1e-12, (k, err)


@pytest.mark.mpi(min_size=2)
def test_misaligned_grids_keep_both_sides():
    """Edges off the global cell grid leave the rule off (it would miss or double pairs)."""
    sim = Simulation(load_scene(BOX), MPI.COMM_WORLD)
    edges = [e.copy() for e in sim.decomp.edges]
    split = int(np.argmax(sim.decomp.dims))
    edges[split][1] += 0.37 * float(sim.grid.size[split])
    sim.set_edges(edges)
    assert sim.once is None


@pytest.mark.mpi(min_size=2)
@pytest.mark.parametrize("dims", [[1, 0, 1], [1, 1, 0]], ids=["split-y", "split-z"])
def test_lees_edwards_pairs_and_rates(dims):
    """Under Lees-Edwards shear the images across the sheared face keep both sides, the rest is once: the
    pair count equals the one-rank count (whose sheared pairs also count twice) and the rates, stress
    tensor included, equal those of both sides everywhere."""
    data = scene_data("bulk-shear-oldroyd-b")
    data["domain"].update(dx=0.05, size=[0.5, 0.6, 0.6], dims=dims, jitter=0.2)
    sc = load_scene(data)
    par = Simulation(sc, MPI.COMM_WORLD)
    par.t = 0.37  # an image offset that is no whole number of cells
    once, rule = _pairs(par)
    assert rule and par.once.sheared == 2
    ser = Simulation(sc, MPI.COMM_SELF)
    ser.t = 0.37
    assert _pairs(ser)[0] == once
    two = Simulation(sc, MPI.COMM_WORLD)
    two.t = 0.37
    two.once = None
    a, b = _rates(par), _rates(two)
    sa, sb = par.stress()["total"], two.stress()["total"]
    for k in a:
        err = np.abs(a[k] - b[k]).max() / np.abs(b[k]).max()
        assert MPI.COMM_WORLD.allreduce(err, op=MPI.MAX) <= 1e-12, (k, err)
    assert np.abs(sa - sb).max() <= 1e-12 * np.abs(sb).max(), (sa, sb)
