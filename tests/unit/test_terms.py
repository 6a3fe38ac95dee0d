"""A scene builds only the terms of the step it needs (terms.build_terms), and the integrator is generic."""

import pytest

from sphve.scene import load_scene
from sphve.terms import BoundaryPairs, FluidPairs, RigidCoupling, build_terms

BOX = {"domain": {"size": [2.0, 2.0, 2.0], "dx": 0.25}, "fluid": {"eta": 1.0, "c_s": 10.0},
       "time": {"t_end": 1.0}}


@pytest.mark.parametrize(("extra", "expected"), [
    ({}, [FluidPairs]),
    ({"walls": {"normal": "z"}}, [FluidPairs, BoundaryPairs]),
    ({"spheres": [{"centre": [1.0, 1.0, 1.0], "radius": 0.5}]}, [FluidPairs, BoundaryPairs, RigidCoupling]),
])
def test_terms_follow_the_scene(extra, expected):
    terms = build_terms(load_scene({**BOX, **extra}))
    assert [type(t) for t in terms] == expected


def test_a_registered_split_runs_between_the_half_kicks():
    """A term with a split hook is called by the integrator once per step, after the first half kick and
    before the drift (the place issue 13's lubrication sweeps take), with no edit of the integrator."""
    from mpi4py import MPI

    from sphve.simulation import Simulation

    sim = Simulation(load_scene(BOX), MPI.COMM_SELF)
    seen = []

    class Probe:
        def split(self, s, dt):
            seen.append((s.step_count, s.t, dt))

    sim.integrator.splits.append(Probe())
    sim.step()
    sim.step()
    assert seen == [(0, 0.0, sim.dt), (1, sim.dt, sim.dt)]
