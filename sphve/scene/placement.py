"""Random non-overlapping placement of equal spheres (random sequential addition) for `Suspension`.

Centres are drawn one at a time, uniform in the box (inside the walls along a wall axis), and kept if
every surface gap to the spheres already placed, minimum image along the periodic axes, is at least the
minimum gap. Deterministic for a seed, so every rank builds the same scene. Random sequential addition
jams near phi = 0.38; well below that it places N spheres in O(N^2) distance checks.
"""

import math

import numpy as np

from ..core.geometry import minimum_image

#: Draws per sphere before the placement gives up (the error names suspension.phi).
ATTEMPTS_PER_SPHERE = 100_000


def sphere_count(phi, radius, size):
    """The number of spheres of ``radius`` whose volume fraction in the box ``size`` is nearest phi."""
    volume = 4.0 / 3.0 * math.pi * radius**3
    return max(1, round(phi * size[0] * size[1] * size[2] / volume))


def random_centres(n, radius, size, periodic, seed, min_gap, existing=()):
    """n centres (n, 3) of spheres of ``radius`` in the box [0, size), each surface gap >= min_gap radii to
    the others and to ``existing`` ((centre, radius) pairs), minimum image along the periodic axes.
    Raises RuntimeError if a sphere finds no room in `ATTEMPTS_PER_SPHERE` draws."""
    rng = np.random.default_rng(seed)
    size = np.asarray(size, dtype=np.float64)
    per = np.asarray(periodic, dtype=bool)
    lo = np.where(per, 0.0, radius * (1.0 + min_gap))
    hi = np.where(per, size, size - radius * (1.0 + min_gap))
    placed = np.array([c for c, _ in existing] + [], dtype=np.float64).reshape(-1, 3)
    reach = np.array([r for _, r in existing], dtype=np.float64) + radius * (1.0 + min_gap)
    out = np.empty((n, 3))
    for k in range(n):
        for _ in range(ATTEMPTS_PER_SPHERE):
            c = lo + (hi - lo) * rng.random(3)
            d = placed - c
            d = minimum_image(d, size, per)
            if not len(d) or np.all(np.einsum("ij,ij->i", d, d) >= reach * reach):
                break
        else:
            raise RuntimeError(f"no room for sphere {k + 1} of {n} after {ATTEMPTS_PER_SPHERE} random draws")
        out[k] = c
        placed = np.vstack([placed, c])
        reach = np.append(reach, radius * (2.0 + min_gap))
    return out
