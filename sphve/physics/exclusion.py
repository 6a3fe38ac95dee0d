"""No fluid inside a solid (``fluid.exclusion = "reflect"``; sphve's, not the paper's): after the drift, a
fluid particle found inside a sphere or beyond a wall plane is put back outside by its depth (its position
reflected in the surface), its velocity untouched, so momentum is kept exactly. Nothing else in the model
stops a particle the solid runs into at low Mach number but the boundary particles' pressure, which starts
dx/2 inside the surface (settle-floor, docs/validation.md)."""

import numpy as np
from numba import njit


@njit(cache=True)
def _reflect_in(x, i, rx, ry, rz, a):
    """Reflect row i in the sphere of radius a centred at (rx, ry, rz) if it lies inside: r -> 2a - r along
    the radius (out along +z from the very centre). True if it moved."""
    dx, dy, dz = x[i, 0] - rx, x[i, 1] - ry, x[i, 2] - rz
    r = np.sqrt(dx * dx + dy * dy + dz * dz)
    if r >= a:
        return False
    if r < 1e-12 * a:
        dx, dy, dz, r = 0.0, 0.0, 1.0, 1.0
        scale = a
    else:
        scale = (2.0 * a - r) / r
    x[i, 0] = rx + dx * scale
    x[i, 1] = ry + dy * scale
    x[i, 2] = rz + dz * scale
    return True


@njit(cache=True)
def exclude_from_spheres(x, kind, n, fluid_code, centre, radius, geo):
    """Reflect the owned fluid rows (the first n) found inside a sphere in its surface (`_reflect_in`), in
    the periodic image of the sphere that holds them; geo = (box_length, periodic, offset), offset the
    Lees-Edwards slide along x of an image one box up z. O(n + spheres): the fluid rows are binned on a
    grid of cells at least the largest radius wide, and each image of a sphere that meets their bounding
    box visits only the cells under it. Returns how many moved."""
    box_length, periodic, offset = geo
    nb = centre.shape[0]
    rows = np.empty(n, np.int64)
    m = 0
    for i in range(n):
        if kind[i] == fluid_code:
            rows[m] = i
            m += 1
    if m == 0 or nb == 0:
        return 0
    lo = np.empty(3)
    hi = np.empty(3)
    for k in range(3):
        lo[k] = x[rows[0], k]
        hi[k] = lo[k]
    for j in range(m):
        for k in range(3):
            v = x[rows[j], k]
            lo[k] = min(lo[k], v)
            hi[k] = max(hi[k], v)
    a_max = radius.max()
    nc = np.empty(3, np.int64)
    size = np.empty(3)
    for k in range(3):  # cells >= a_max/2 wide, at most 256 along an axis
        span = hi[k] - lo[k]
        nc[k] = max(1, min(256, int(2.0 * span / a_max)))
        size[k] = max(span / nc[k], 1e-300)
    cell = np.empty(m, np.int64)
    count = np.zeros(nc[0] * nc[1] * nc[2] + 1, np.int64)
    for j in range(m):
        c = 0
        for k in range(3):
            ck = min(nc[k] - 1, int((x[rows[j], k] - lo[k]) / size[k]))
            c = c * nc[k] + ck
        cell[j] = c
        count[c + 1] += 1
    for c in range(1, count.shape[0]):
        count[c] += count[c - 1]
    order = np.empty(m, np.int64)
    xc = np.empty((m, 3))  # the rows' positions in cell order: contiguous reads below
    fill = count[:-1].copy()
    for j in range(m):
        q = fill[cell[j]]
        order[q] = rows[j]
        for k in range(3):
            xc[q, k] = x[rows[j], k]
        fill[cell[j]] += 1
    moved = 0
    kz_w = 1 if periodic[2] else 0  # image shifts -k_w .. k_w along each axis
    ky_w = 1 if periodic[1] else 0
    kx_w = 1 if periodic[0] else 0
    i0 = np.empty(3, np.int64)
    i1 = np.empty(3, np.int64)
    ic = np.empty(3)
    for b in range(nb):
        a = radius[b]
        for kz in range(-kz_w, kz_w + 1):
            sx = centre[b, 0] + kz * offset
            # the x images that can meet [lo, hi]: around the one slid back into the box
            kx0 = -np.floor(sx / box_length[0]) if periodic[0] else 0.0
            for jx in range(-kx_w, kx_w + 1):
                kx = kx0 + jx
                for ky in range(-ky_w, ky_w + 1):
                    ic[0] = sx + kx * box_length[0]
                    ic[1] = centre[b, 1] + ky * box_length[1]
                    ic[2] = centre[b, 2] + kz * box_length[2]
                    empty = False
                    for k in range(3):
                        if ic[k] + a < lo[k] or ic[k] - a > hi[k]:
                            empty = True
                            break
                        i0[k] = max(0, min(nc[k] - 1, int((ic[k] - a - lo[k]) / size[k])))
                        i1[k] = max(0, min(nc[k] - 1, int((ic[k] + a - lo[k]) / size[k])))
                    if empty:
                        continue
                    for cx in range(i0[0], i1[0] + 1):
                        for cy in range(i0[1], i1[1] + 1):
                            for cz in range(i0[2], i1[2] + 1):
                                c = (cx * nc[1] + cy) * nc[2] + cz
                                for q in range(count[c], count[c + 1]):
                                    ex = xc[q, 0] - ic[0]
                                    ey = xc[q, 1] - ic[1]
                                    ez = xc[q, 2] - ic[2]
                                    if ex * ex + ey * ey + ez * ez < a * a:
                                        if _reflect_in(x, order[q], ic[0], ic[1], ic[2], a):
                                            moved += 1
                                            for k in range(3):
                                                xc[q, k] = x[order[q], k]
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
