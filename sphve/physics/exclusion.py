"""No fluid inside a solid (``fluid.exclusion = "reflect"``; sphve's, not the paper's): after the drift, a
fluid particle found inside a sphere or beyond a wall plane is put back outside by its depth (its position
reflected in the surface), its velocity untouched, so momentum is kept exactly. Nothing else in the model
stops a particle the solid runs into at low Mach number but the boundary particles' pressure, which starts
dx/2 inside the surface (settle-floor, docs/validation.md)."""

import numpy as np
from numba import njit

from ..core.geometry import image_of_centre


@njit(cache=True)
def exclude_from_spheres(x, kind, n, fluid_code, centre, radius, geo):
    """Reflect the owned fluid rows (the first n) found inside a sphere in its surface: r -> 2a - r along the
    radius from the nearest image of the centre; geo = (box_length, periodic, offset). Returns how many."""
    box_length, periodic, offset = geo
    moved = 0
    xi = np.empty(3)
    for i in range(n):
        if kind[i] != fluid_code:
            continue
        for b in range(centre.shape[0]):
            for m in range(3):
                xi[m] = x[i, m]
            rx, ry, rz, _ = image_of_centre(xi, centre[b], box_length, periodic, offset)
            dx, dy, dz = xi[0] - rx, xi[1] - ry, xi[2] - rz
            r = np.sqrt(dx * dx + dy * dy + dz * dz)
            a = radius[b]
            if r < a:
                if r < 1e-12 * a:  # at the centre: out along +z
                    dx, dy, dz, r = 0.0, 0.0, 1.0, 1.0
                    scale = a
                else:
                    scale = (2.0 * a - r) / r
                x[i, 0] = rx + dx * scale
                x[i, 1] = ry + dy * scale
                x[i, 2] = rz + dz * scale
                moved += 1
    return moved


@njit(cache=True)
def exclude_from_walls(x, kind, n, fluid_code, lo, hi, walled):
    """Reflect the owned fluid rows beyond a wall plane (x_k < lo_k or x_k > hi_k along a ``walled`` axis) in
    it. Returns how many."""
    moved = 0
    for i in range(n):
        if kind[i] != fluid_code:
            continue
        out = False
        for k in range(3):
            if walled[k]:
                if x[i, k] < lo[k]:
                    x[i, k] = 2.0 * lo[k] - x[i, k]
                    out = True
                elif x[i, k] > hi[k]:
                    x[i, k] = 2.0 * hi[k] - x[i, k]
                    out = True
        moved += out
    return moved
