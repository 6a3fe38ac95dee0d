"""The particle fields of a rank and their roles: which migrate, which travel to ghosts, which are rates.

A rank's particles are a dict of numpy arrays keyed by the field names below (``sim.p``), all with one
row per owned particle. The kind codes name what a particle is; use them by name, never as numbers.
"""

from dataclasses import dataclass

import numpy as np

#: Particle kinds (the H5MD ``species``): a fluid particle, a wall boundary particle, a sphere's one.
FLUID, WALL, SPHERE = 0, 1, 2
KIND_NAMES = {FLUID: "fluid", WALL: "wall", SPHERE: "sphere"}

#: The identity conformation tensor as six components xx, xy, xz, yy, yz, zz.
IDENTITY6 = (1.0, 0.0, 0.0, 1.0, 0.0, 1.0)


@dataclass(frozen=True)
class Field:
    """One per-particle array: trailing ``columns`` (0 for a scalar), dtype, and its role.

    ``rate``: recomputed by every rate evaluation and never migrated; ``ghost``: how the halo sends it to
    the ghost copies ("velocity" fields get the periodic image's velocity shift), None if ghosts need
    not know it; ``polymer``: exists only when the scene evolves a conformation tensor.
    """

    name: str
    columns: int
    dtype: type
    rate: bool = False
    ghost: str | None = None
    polymer: bool = False
    doc: str = ""


FIELDS = (
    Field("x", 3, np.float64, doc="position (the halo builds the ghosts' positions itself)"),
    Field("v", 3, np.float64, ghost="velocity", doc="velocity (boundary particles: rigid-body velocity)"),
    Field("kind", 0, np.int8, ghost="scalar", doc="FLUID, WALL or SPHERE"),
    Field("body", 0, np.int32, ghost="scalar", doc="wall (0 low, 1 high) or sphere index; -1 for fluid"),
    Field("gid", 0, np.int64, doc="global particle id, independent of the rank count"),
    Field("c", 6, np.float64, ghost="scalar", polymer=True, doc="conformation tensor xx, xy, xz, yy, yz, zz"),
    Field("a", 3, np.float64, rate=True, doc="acceleration dv/dt (Eq. 1)"),
    Field("d", 0, np.float64, rate=True, doc="number density (Eq. 2)"),
    Field("cdot", 6, np.float64, rate=True, polymer=True, doc="dc/dt (Eq. 5)"),
)
FIELD = {f.name: f for f in FIELDS}


def fields(polymer):
    """The fields a scene has: all but the polymer ones when it has no polymer."""
    return [f for f in FIELDS if polymer or not f.polymer]


def rate_names(polymer):
    """Names of the rate fields (dropped before a migration, filled by the rate evaluation)."""
    return tuple(f.name for f in fields(polymer) if f.rate)


def ghost_fields(polymer):
    """(name, halo kind) of the fields the ghost copies carry, in a fixed order."""
    return [(f.name, f.ghost) for f in fields(polymer) if f.ghost is not None]


def complete(p, polymer):
    """Add the conformation tensor (c = I) and zeroed rate arrays to freshly built particles ``p``."""
    n = len(p["x"])
    if polymer:
        p["c"] = np.tile(np.array(IDENTITY6), (n, 1))
    for f in fields(polymer):
        if f.rate:
            p[f.name] = np.zeros((n, f.columns) if f.columns else n, dtype=f.dtype)
    return p


def without_rates(p, polymer):
    """The state fields of ``p`` only (what a migration moves)."""
    rates = rate_names(polymer)
    return {k: a for k, a in p.items() if k not in rates}
