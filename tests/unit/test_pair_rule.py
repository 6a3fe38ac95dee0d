"""The owned-ghost rule on one rank (`core.pair_rule`): a periodic box's image pairs evaluated once.

References: the rule of both sides (every pair with a periodic image evaluated from each side) counts each
such pair twice, so the rule's count is both sides' minus half their ghost pairs (exact integers); its
rates are the same sums in another order (equal to rounding, 1e-12), with spheres and walls too.
"""

import numpy as np
import pytest
from mpi4py import MPI

from sphve.core.neighbours import count_pairs
from sphve.core.pair_rule import OncePairs
from sphve.core.simulation import Simulation
from sphve.scene import load_scene, scene_data

BOX = {"domain": {"size": [0.6, 0.6, 0.6], "dx": 0.05, "jitter": 0.2},
       "fluid": {"eta": 1.0, "beta": 0.5, "relaxation_time": 0.5, "c_s": 10.0}, "time": {"t_end": 1.0}}
SPHERE = {"domain": {"size": [2.0, 2.0, 2.0], "dx": 0.1, "jitter": 0.1},
          "fluid": {"eta": 1.0, "beta": 0.5, "relaxation_time": 0.5, "c_s": 10.0},
          "walls": {"normal": "z", "velocity_low": [-1, 0, 0], "velocity_high": [1, 0, 0]},
          "spheres": [{"centre": [1.0, 1.0, 1.0], "radius": 0.4}], "time": {"t_end": 1.0}}


def _ghost_pairs(table, pos, perm, n_owned, r_cut):
    """Pairs within r_cut that have a ghost partner, in a plain double loop over the sorted rows."""
    x = np.stack([pos.xs, pos.ys, pos.zs], axis=1)
    owned = perm < n_owned
    d2 = ((x[owned][:, None, :] - x[~owned][None, :, :]) ** 2).sum(axis=2)
    return int((d2 < r_cut * r_cut).sum())


def test_image_pairs_once_on_one_rank():
    sim = Simulation(load_scene(BOX), MPI.COMM_SELF)
    assert isinstance(sim.once, OncePairs)
    halo, _, place = sim.ghosts([], [])
    cols = sim.columns(halo, place)
    once = int(count_pairs(cols.table, cols.pos, sim.r_cut))
    sim.once = None
    halo, _, place = sim.ghosts([], [])
    cols = sim.columns(halo, place)
    both = int(count_pairs(cols.table, cols.pos, sim.r_cut))
    ghost = _ghost_pairs(cols.table, cols.pos, cols.perm, sim.n_owned, sim.r_cut)
    assert ghost > 0 and ghost % 2 == 0
    assert once == both - ghost // 2, (once, both, ghost)


def _sheared():
    data = scene_data("suspension-rheology")
    data["domain"].update(size=[0.5, 0.6, 0.6], dx=0.05)
    data["suspension"].update(phi=0.05, radius=0.1)
    return data


@pytest.mark.parametrize("data", [BOX, SPHERE, _sheared()], ids=["box", "sphere-walls", "le-spheres"])
def test_rates_equal_to_both_sides(data):
    """The rates and the stress tensor (its pair virial counts a pair with a ghost once or half)."""
    one = Simulation(load_scene(data), MPI.COMM_SELF)
    two = Simulation(load_scene(data), MPI.COMM_SELF)
    assert one.once is not None
    two.once = None
    out = []
    for sim in (one, two):
        sim.t = 0.37  # a Lees-Edwards image offset of no whole number of cells
        sim.p["v"][:] += 0.3 * np.sin(2 * np.pi * sim.p["x"][:, [2, 0, 1]])
        sim.evaluate_rates()
        out.append({k: sim.p[k].copy() for k in ("d", "a", "cdot")} | {"stress": sim.stress()["total"]})
    for k in out[0]:
        err = np.abs(out[0][k] - out[1][k]).max() / np.abs(out[1][k]).max()
        assert err <= 1e-12, (k, err)


def test_centres_clamp_rows_on_a_shared_face():
    """A row a rounding error past a shared face sits in the owned cell next to it, on a wall face not."""
    rule = OncePairs(np.zeros(3), np.full(3, 0.1), np.array([0, 0, 0]), np.array([5, 10, 10]),
                     np.array([True, True, False]), np.array([True, True, False]))
    x = np.array([[0.5, -1e-17, -0.05]])
    c = rule.centres(x)
    assert np.allclose(c, [[0.45, 0.05, -0.05]])
