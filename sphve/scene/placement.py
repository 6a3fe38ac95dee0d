"""Random non-overlapping placement of equal spheres for `Suspension`, in two forms.

"sequential" (random sequential addition): centres are drawn one at a time, uniform in the box (inside the
walls along a wall axis), and kept if every surface gap to the spheres already placed, minimum image along
the periodic axes, is at least the minimum gap; it jams near phi = 0.38. "relaxed": all centres drawn at
once, then overlaps pushed apart pair by pair until every gap is at least the minimum gap (an overlap
removal, as in the random-packing generators); it reaches the dense end (phi 0.4-0.5) that addition cannot.
Both are deterministic for a seed, so every rank builds the same scene.
"""

import math

import numpy as np

from ..core.geometry import minimum_image

#: Draws per sphere before the placement gives up (the error names suspension.phi).
ATTEMPTS_PER_SPHERE = 100_000
#: Sweeps of the overlap removal before it gives up.
RELAX_SWEEPS = 20_000
#: The overlap removal pushes a pair to this factor times the smallest centre distance (else the pushes
#: converge on contact, never clearing it).
SLACK = 1.001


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


def relaxed_centres(n, radius, size, periodic, seed, min_gap, existing=()):
    """n centres (n, 3) as `random_centres` gives (same gaps, same images, same ``existing``), from n uniform
    draws whose overlaps are then removed: each sweep moves both spheres of every pair closer than the
    minimum gap apart along their line of centres by half the shortfall to `SLACK` times it (an
    ``existing`` sphere stays and the other moves the whole of it), and keeps the centres inside the walls.
    Raises RuntimeError after `RELAX_SWEEPS` sweeps with an overlap left."""
    rng = np.random.default_rng(seed)
    size = np.asarray(size, dtype=np.float64)
    per = np.asarray(periodic, dtype=bool)
    lo = np.where(per, 0.0, radius * (1.0 + min_gap))
    hi = np.where(per, size, size - radius * (1.0 + min_gap))
    fixed = np.array([c for c, _ in existing], dtype=np.float64).reshape(-1, 3)
    fixed_reach = np.array([r for _, r in existing], dtype=np.float64) + radius * (1.0 + min_gap)
    x = lo + (hi - lo) * rng.random((n, 3))
    reach = radius * (2.0 + min_gap)
    iu, ju = np.triu_indices(n, 1)
    for _ in range(RELAX_SWEEPS):
        d = minimum_image(x[ju] - x[iu], size, per)
        r = np.sqrt(np.einsum("ij,ij->i", d, d))
        close = r < reach
        f = minimum_image(x[:, None, :] - fixed[None, :, :], size, per).reshape(-1, 3)
        rf = np.sqrt(np.einsum("ij,ij->i", f, f))
        reach_f = np.tile(fixed_reach, n)
        close_f = rf < reach_f
        if not close.any() and not close_f.any():
            return x
        move = np.zeros_like(x)
        k = np.flatnonzero(close)
        push = _apart(d[k], r[k], 0.5 * (reach * SLACK - r[k]))
        np.add.at(move, ju[k], push)
        np.add.at(move, iu[k], -push)
        k = np.flatnonzero(close_f)
        np.add.at(move, k // max(len(fixed), 1), _apart(f[k], rf[k], reach_f[k] * SLACK - rf[k]))
        x = x + move
        x = np.where(per, np.mod(x, size), np.clip(x, lo, hi))
    raise RuntimeError(f"overlaps left among {n} spheres after {RELAX_SWEEPS} sweeps of overlap removal")


def _apart(d, r, length):
    """Displacements of ``length`` along the separations d (rows; r their norms), a fixed axis where r = 0."""
    unit = np.where(r[:, None] > 0, d / np.where(r > 0, r, 1.0)[:, None], np.array([1.0, 0.0, 0.0]))
    return unit * length[:, None]
