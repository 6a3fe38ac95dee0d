"""The modified velocity Verlet of Groot & Warren with lambda = 1/2 (physics.md 7.1), for fluid and bodies.

One step of every registered group (the fluid particles, the rigid spheres):
  kick(dt/2); split(dt/2); drift(dt); [rates at the new positions with the predicted velocities];
  kick(dt/2); split(dt/2); settle.
The split operators (e.g. the lubrication of the short-range term) follow each half kick, so every kick is
damped before the velocities are used: for a sphere driven by a constant force against a stiff
lubrication resistance this gives the exact terminal velocity, both for the drift and at the end of the
step (a split between the drift and the second kick would leave that kick undamped and drift the pair up
to twice too fast: docs/validation.md).
For the fluid: v~ = v + dt/2 a, c~ = c + dt/2 cdot, r += dt v~, rates at (r, v~, c~), v = v~ + dt/2 a,
c = c~ + dt/2 cdot. The bodies take the same split and place their boundary particles after the drift.
"""

import numpy as np
from numba import njit, prange

from ..physics.exclusion import exclude_from_walls
from .state import FLUID


@njit(cache=True, parallel=True)
def advance(y, h, rate):
    """y += h * rate, row by row in parallel (half kicks of v and c, the drift of x); no temporaries."""
    for i in prange(y.shape[0]):
        for m in range(y.shape[1]):
            y[i, m] += h * rate[i, m]


class FluidGroup:
    """The SPH particles' share of the step: half kicks of v (and c), the drift of x; with ``walls`` = (lo,
    hi, walled axes) the fluid found beyond a wall plane after the drift is reflected back
    (``fluid.exclusion = "reflect"``, `physics.exclusion`)."""

    def __init__(self, polymer, walls=None):
        self.polymer = polymer
        self.walls = walls
        self.excluded = 0  # fluid rows put back by the exclusion in the last drift (this rank)

    def kick(self, sim, h):
        p = sim.p
        advance(p["v"], h, p["a"])
        if self.polymer:
            advance(p["c"], h, p["cdot"])

    def drift(self, sim, dt):
        advance(sim.p["x"], dt, sim.p["v"])
        if self.walls is not None:
            lo, hi, walled = self.walls
            self.excluded = exclude_from_walls(sim.p["x"], sim.p["kind"], sim.n_owned, FLUID, lo, hi, walled)

    def settle(self, sim):
        """Nothing depends on the fluid's new velocities."""

    def refresh(self, sim):
        """Nothing to find again after a migration."""

    def max_acceleration(self, sim):
        """Largest |a| of this rank's particles (the acceleration limit of dt; reduced by the caller)."""
        a = sim.p["a"]
        return float(np.sqrt(np.einsum("ij,ij->i", a, a).max())) if len(a) else 0.0


class VelocityVerlet:
    """Steps a simulation's groups (objects with kick, drift and settle) and its split operators."""

    def __init__(self, groups, splits=()):
        self.groups = list(groups)
        self.splits = list(splits)

    def step(self, sim, dt):
        """One step of size dt; ``sim.evaluate_rates`` computes the rates at the predicted state."""
        with sim.timers("integrate"):
            for g in self.groups:
                g.kick(sim, 0.5 * dt)
        for op in self.splits:
            op.split(sim, 0.5 * dt)
        with sim.timers("integrate"):
            for g in self.groups:
                g.drift(sim, dt)
        sim.advance_clock(dt)
        sim.evaluate_rates()
        with sim.timers("integrate"):
            for g in self.groups:
                g.kick(sim, 0.5 * dt)
        for op in self.splits:
            op.split(sim, 0.5 * dt)
        with sim.timers("integrate"):
            for g in self.groups:
                g.settle(sim)
