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
