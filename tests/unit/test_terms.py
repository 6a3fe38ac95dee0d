"""A scene builds only the terms of the step it needs (terms.build_terms): one sphere and no walls gets no
short-range term at all; and the integrator is generic."""

import pytest

from sphve.model import Coefficients
from sphve.scene import load_scene
from sphve.terms import BoundaryPairs, FluidPairs, RigidCoupling, ShortRange, build_terms

BOX = {"domain": {"size": [2.0, 2.0, 2.0], "dx": 0.2}, "fluid": {"eta": 1.0, "c_s": 10.0},
       "time": {"t_end": 1.0}}
PAIR = [{"centre": [0.5, 1.0, 1.0], "radius": 0.4}, {"centre": [1.5, 1.0, 1.0], "radius": 0.4}]


@pytest.mark.parametrize(("extra", "expected"), [
    ({}, [FluidPairs]),
    ({"walls": {"normal": "z"}}, [FluidPairs, BoundaryPairs]),
    ({"spheres": [{"centre": [1.0, 1.0, 1.0], "radius": 0.5}]}, [FluidPairs, BoundaryPairs, RigidCoupling]),
    ({"spheres": PAIR}, [FluidPairs, BoundaryPairs, RigidCoupling, ShortRange]),
    ({"spheres": PAIR, "lubrication": {"enabled": False}}, [FluidPairs, BoundaryPairs, RigidCoupling]),
])
def test_terms_follow_the_scene(extra, expected):
    scene = load_scene({**BOX, **extra})
    terms = build_terms(scene, Coefficients.from_scene(scene))
    assert [type(t) for t in terms] == expected


def test_a_registered_split_runs_between_the_half_kicks():
    """A term with a split hook is called by the integrator twice per step for dt/2, before and after the
    drift, between the half kicks (where the lubrication sweeps run), with no edit of the integrator."""
    from mpi4py import MPI

    from sphve.simulation import Simulation

    sim = Simulation(load_scene(BOX), MPI.COMM_SELF)
    seen = []

    class Probe:
        def split(self, s, h):
            seen.append((s.step_count, h, float(s.p["x"][0, 0])))

    sim.integrator.splits.append(Probe())
    sim.p["v"][:, 0] = 1.0  # so the drift shows between the two calls
    sim.step()
    x0 = seen[0][2]
    h = 0.5 * sim.dt
    assert seen == [(0, h, x0), (0, h, pytest.approx(x0 + sim.dt))]
