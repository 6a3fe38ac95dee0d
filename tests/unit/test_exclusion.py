"""`fluid.exclusion = "reflect"` (`sphve.physics.exclusion`): fluid found inside a sphere or beyond a wall is
put back outside by its depth, the velocity untouched. References: the reflection r -> 2a - r along the
radius (sphere, nearest periodic image) and x -> 2 lo - x (wall), exact."""

import numpy as np
import pytest

from sphve.core.state import FLUID, SPHERE
from sphve.physics.exclusion import exclude_from_spheres, exclude_from_walls


def test_fluid_inside_a_sphere_is_reflected_in_its_surface():
    box = np.array([4.0, 4.0, 4.0])
    per = np.array([True, True, True])
    centre = np.array([[0.2, 2.0, 2.0]])  # near the x boundary: the row at x = 3.9 sees the image at 4.2
    x = np.array([[0.2, 2.0, 2.7],  # inside, 0.3 deep: to 1.3 from the centre
                  [3.9, 2.0, 2.0],  # inside the periodic image (r = 0.3): to r = 1.7
                  [0.2, 2.0, 3.2],  # outside: untouched
                  [0.2, 2.5, 2.0]])  # inside, but a sphere particle: untouched
    kind = np.array([FLUID, FLUID, FLUID, SPHERE], dtype=np.int8)
    before = x.copy()
    n = exclude_from_spheres(x, kind, 4, FLUID, centre, np.array([1.0]), (box, per, 0.0))
    assert n == 2
    assert x[0] == pytest.approx([0.2, 2.0, 3.3])
    assert x[1] == pytest.approx([4.2 - 1.7, 2.0, 2.0])
    assert np.array_equal(x[2:], before[2:])


def test_fluid_beyond_a_wall_is_reflected_in_the_plane():
    x = np.array([[1.0, 0.5, -0.02], [1.0, 0.5, 3.05], [1.0, -0.1, 1.0]])
    kind = np.array([FLUID, FLUID, FLUID], dtype=np.int8)
    n = exclude_from_walls(x, kind, 3, FLUID, np.zeros(3), np.array([2.0, 2.0, 3.0]),
                           np.array([False, False, True]))
    assert n == 2
    assert x[0, 2] == pytest.approx(0.02) and x[1, 2] == pytest.approx(2.95)
    assert x[2, 1] == -0.1  # y is periodic: not a wall


def test_exclusion_keeps_the_fluid_out_of_a_sphere_pushed_onto_it():
    """A sphere driven fast into the fluid of a closed box for a few steps: with "reflect" no owned fluid
    particle is inside it after any step (the criterion of settle-floor), where without it some are."""
    from mpi4py import MPI

    from sphve.core.simulation import Simulation
    from sphve.scene import load_scene

    def run(mode):
        d = {"domain": {"size": [3.0, 3.0, 3.0], "dx": 0.25}, "fluid": {"eta": 0.2, "c_s": 1.0,
             "exclusion": mode}, "time": {"t_end": 1.0}, "walls": [{"normal": "z"}],
             "spheres": [{"centre": [1.5, 1.5, 1.5], "radius": 0.75, "motion": "prescribed",
                          "velocity": [0.0, 0.0, -0.3]}]}
        sim = Simulation(load_scene(d), MPI.COMM_SELF)
        sim.initialise()
        inside = []
        for _ in range(20):
            sim.step()
            fl = sim.fluid_mask()
            r = np.linalg.norm(sim.p["x"][fl] - sim.spheres.centre[0], axis=1)
            inside.append(int((r < 0.75).sum()))
        return inside, sim

    without, _ = run("none")
    with_, sim = run("reflect")
    assert max(without) > 0  # the set-up does push fluid in
    assert max(with_) == 0


def _reflect_direct(x, kind, centre, radius, box, periodic, offset):
    """The reference: every fluid row against the nearest image of every sphere (O(rows x spheres))."""
    x = x.copy()
    moved = 0
    for i in np.flatnonzero(kind == FLUID):
        for c, a in zip(centre, radius, strict=True):
            r_c = c.astype(float).copy()
            if periodic[2]:
                k = np.floor((x[i, 2] - r_c[2]) / box[2] + 0.5)
                r_c[2] += box[2] * k
                r_c[0] += offset * k
            for m in (0, 1):
                if periodic[m]:
                    r_c[m] += box[m] * np.floor((x[i, m] - r_c[m]) / box[m] + 0.5)
            d = x[i] - r_c
            r = np.linalg.norm(d)
            if r < a:
                x[i] = r_c + d * (2 * a - r) / r
                moved += 1
    return x, moved


@pytest.mark.parametrize("offset", [0.0, 1.3, 7.9])
def test_binned_exclusion_matches_the_direct_search(offset):
    """The grid-binned `exclude_from_spheres` moves the same rows to the same places as a direct search over
    every sphere's nearest image (periodic box, Lees-Edwards offsets 0, 1.3 and 7.9 > L_x, spheres across
    the boundaries, sphere rows untouched)."""
    rng = np.random.default_rng(7)
    box = np.array([4.0, 3.0, 5.0])
    per = np.array([True, True, True])
    x = rng.random((3000, 3)) * box
    kind = np.where(rng.random(3000) < 0.9, FLUID, SPHERE).astype(np.int8)
    centre = np.array([[0.1, 1.5, 2.5], [2.0, 2.9, 4.9], [3.5, 0.4, 0.2], [2.0, 1.5, 2.5]])
    radius = np.array([0.6, 0.5, 0.7, 0.4])
    ref, n_ref = _reflect_direct(x, kind, centre, radius, box, per, offset)
    got = x.copy()
    n = exclude_from_spheres(got, kind, len(x), FLUID, centre, radius, (box, per, offset))
    assert n_ref > 50 and n == n_ref
    assert np.allclose(got, ref, rtol=0, atol=1e-12)
    # a walled z (no z images) and the owned rows only (the last 500 rows are ghosts: untouched)
    per = np.array([True, True, False])
    ref, n_ref = _reflect_direct(x[:2500], kind[:2500], centre, radius, box, per, 0.0)
    got = x.copy()
    n = exclude_from_spheres(got, kind, 2500, FLUID, centre, radius, (box, per, 0.0))
    assert n == n_ref and np.allclose(got[:2500], ref, rtol=0, atol=1e-12)
    assert np.array_equal(got[2500:], x[2500:])
