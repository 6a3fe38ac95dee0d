"""The terms of a step, each one module and one registration (`build_terms`).

A term is an object with any of these hooks, which the step calls in this order:

* ``pairs(sim, work)``: add its pair contributions to the rate evaluation's sums (`PairWork`);
* ``bodies(sim, solid_force)``: turn the SPH forces on boundary particles into rigid-body forces;
* ``split(sim, h)``: a split operator of the integrator, applied for h = dt/2 before and after the drift,
  between the half kicks (the lubrication of `ShortRange`);
* ``position_forces(sim, centre, out)`` with ``substeps(sim, dt)``: position-dependent forces on the
  spheres that their drift integrates by velocity-Verlet sub-steps (the repulsion of `ShortRange`).

``uses`` names the `PairWork` entries a pairs hook reads, so the rate evaluation can free every entry
that no later term needs. A scene builds only the terms it needs: nothing is compiled, allocated or run
for an absent feature.
"""

from . import short_range
from .boundary_pairs import BoundaryPairs
from .fluid_pairs import FluidPairs
from .rigid_coupling import RigidCoupling
from .short_range import ShortRange


def build_terms(scene, coef):
    """The terms of ``scene``'s step, in the order they run (``coef``: its `model.Coefficients`)."""
    terms = [FluidPairs()]
    if scene.walls or scene.spheres:
        terms.append(BoundaryPairs())
    if scene.spheres:
        terms.append(RigidCoupling())
    if scene.spheres and short_range.needed(scene):
        terms.append(ShortRange(scene, coef))
    return terms


__all__ = ["BoundaryPairs", "FluidPairs", "RigidCoupling", "ShortRange", "build_terms"]
