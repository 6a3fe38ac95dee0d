"""A scene builds only the terms of the step it needs (terms.build_terms): one sphere and no walls gets no
short-range term at all; and the integrator is generic."""

import pytest

from sphve.core.model import Coefficients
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
    """A term with a split hook is called by the integrator twice per step for dt/2, after each half kick
    (before the drift, and after the rates at the new positions), with no edit of the integrator."""
    from mpi4py import MPI

    from sphve.core.simulation import Simulation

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
    assert seen == [(0, h, x0), (1, h, pytest.approx(x0 + sim.dt))]


def test_split_after_each_kick_gives_the_exact_terminal_velocity():
    """A body driven by a constant acceleration a against a stiff linear damping mu, the damping as the
    split operator (its backward-Euler update, as the lubrication sweeps): at the fixed point the body moves
    at the exact terminal velocity a/mu per step, and its end-of-step velocity is that too. Reference:
    dv/dt = a - mu v. With mu dt/2 = 10 an undamped kick (a split between the drift and the second kick)
    would move it at 1.83 a/mu."""
    from contextlib import nullcontext

    from sphve.core.integrator import VelocityVerlet

    a, mu, dt = 1.0, 2000.0, 0.01

    class Body:
        x, v = 0.0, 0.0

        def kick(self, sim, h):
            self.v += h * a

        def drift(self, sim, h):
            self.x += h * self.v

        def settle(self, sim):
            pass

    class Damping:
        def split(self, sim, h):
            body.v /= 1.0 + mu * h

    class Sim:
        def timers(self, name):
            return nullcontext()

        def advance_clock(self, h):
            pass

        def evaluate_rates(self):
            pass

    body, sim = Body(), Sim()
    vv = VelocityVerlet([body], [Damping()])
    for _ in range(50):
        vv.step(sim, dt)
    x0 = body.x
    vv.step(sim, dt)
    assert (body.x - x0) / dt == pytest.approx(a / mu, rel=1e-12)
    assert body.v == pytest.approx(a / mu, rel=1e-12)
