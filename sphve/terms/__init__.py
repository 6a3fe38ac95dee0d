"""The terms of a step, each one module and one registration (`build_terms`).

A term is an object with any of these hooks, which the step calls in this order:

* ``pairs(sim, work)``: add its pair contributions to the rate evaluation's sums (`PairWork`);
* ``bodies(sim, solid_force)``: turn the SPH forces on boundary particles into rigid-body forces;
* ``split(sim, dt)``: a split operator of the integrator, applied between the first half kick and the
  drift (issue 13's lubrication sweeps go here).

``uses`` names the `PairWork` entries a pairs hook reads, so the rate evaluation can free every entry
that no later term needs. A scene builds only the terms it needs: nothing is compiled, allocated or run
for an absent feature.
"""

from .boundary_pairs import BoundaryPairs
from .fluid_pairs import FluidPairs
from .rigid_coupling import RigidCoupling


def build_terms(scene):
    """The terms of ``scene``'s step, in the order they run."""
    terms = [FluidPairs()]
    if scene.walls is not None or scene.spheres:
        terms.append(BoundaryPairs())
    if scene.spheres:
        terms.append(RigidCoupling())
    return terms


__all__ = ["BoundaryPairs", "FluidPairs", "RigidCoupling", "build_terms"]
