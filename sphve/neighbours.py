"""Cell list over a rank's owned + ghost particles: each unordered pair within r_cut is visited once.

Cells are r_cut/k wide (k = 2 by default) and a half stencil of neighbouring cells, pruned to the
cells that can hold a partner within r_cut, is traversed from every cell, so a pair pass does
about half the work of a gather loop and tests ~1.7 times fewer candidates than 27 cells of r_cut.
"""

import numpy as np
from numba import njit


class CellGrid:
    """Regular grid of cells at least r_cut/k wide covering [lo, hi] (the subdomain plus its ghosts)."""

    def __init__(self, lo, hi, r_cut, k=2):
        lo = np.asarray(lo, dtype=np.float64)
        hi = np.asarray(hi, dtype=np.float64)
        self.ncell = np.maximum(1, np.floor((hi - lo) / (r_cut / k)).astype(np.int64))
        self.lo = lo
        self.size = (hi - lo) / self.ncell
        self.stencil = half_stencil(self.size, r_cut, k)

    def cell_index(self, x):
        """Flat cell index of each position (clamped to the grid), for cell-ordered storage."""
        c = np.clip(np.floor((x - self.lo) / self.size).astype(np.int64), 0, self.ncell - 1)
        return (c[:, 0] * self.ncell[1] + c[:, 1]) * self.ncell[2] + c[:, 2]

    def build(self, x):
        """Sort particle indices by cell; returns (start, order, cell) arrays for the pair kernels."""
        return build_cells(x, self.lo, self.size, self.ncell)


def half_stencil(size, r_cut, k):
    """Cell offsets o > 0 (lexicographically) whose cells can hold a point within r_cut of the home cell."""
    rng = range(-k, k + 1)
    out = []
    for ox in rng:
        for oy in rng:
            for oz in rng:
                if (ox, oy, oz) <= (0, 0, 0):
                    continue
                gap = [max(abs(o) - 1, 0) * s for o, s in zip((ox, oy, oz), size, strict=True)]
                if sum(g * g for g in gap) < r_cut * r_cut:
                    out.append((ox, oy, oz))
    return np.array(out, dtype=np.int64).reshape(-1, 3)


@njit(cache=True)
def build_cells(x, lo, size, ncell):
    """Counting sort of particles into cells; indices outside the grid are clamped to the edge cells."""
    n = x.shape[0]
    nc = ncell[0] * ncell[1] * ncell[2]
    cell = np.empty((n, 3), np.int64)
    flat = np.empty(n, np.int64)
    count = np.zeros(nc + 1, np.int64)
    for i in range(n):
        for d in range(3):
            c = int(np.floor((x[i, d] - lo[d]) / size[d]))
            if c < 0:
                c = 0
            elif c >= ncell[d]:
                c = ncell[d] - 1
            cell[i, d] = c
        f = (cell[i, 0] * ncell[1] + cell[i, 1]) * ncell[2] + cell[i, 2]
        flat[i] = f
        count[f + 1] += 1
    for k in range(nc):
        count[k + 1] += count[k]
    fill = count[:nc].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        f = flat[i]
        order[fill[f]] = i
        fill[f] += 1
    return count, order, cell


@njit(inline="always", cache=True)
def neighbour_cell(c, s, ncell, stencil):
    """Flat index of the cell at stencil offset s from flat cell c, or -1 outside the grid."""
    nx, ny, nz = ncell[0], ncell[1], ncell[2]
    cz = c % nz
    cy = (c // nz) % ny
    cx = c // (ny * nz)
    px = cx + stencil[s, 0]
    py = cy + stencil[s, 1]
    pz = cz + stencil[s, 2]
    if px < 0 or px >= nx or py < 0 or py >= ny or pz < 0 or pz >= nz:
        return -1
    return (px * ny + py) * nz + pz


@njit(cache=True)
def count_pairs(n_owned, x, start, order, ncell, stencil, r_cut):
    """Unordered pairs closer than r_cut with at least one owned particle: the work of one pair pass."""
    rc2 = r_cut * r_cut
    total = 0
    for c in range(start.shape[0] - 1):
        for ia in range(start[c], start[c + 1]):
            a = order[ia]
            for s in range(-1, stencil.shape[0]):
                c2 = c if s < 0 else neighbour_cell(c, s, ncell, stencil)
                if c2 < 0:
                    continue
                b0 = ia + 1 if s < 0 else start[c2]
                for ib in range(b0, start[c2 + 1]):
                    b = order[ib]
                    if a >= n_owned and b >= n_owned:
                        continue
                    r2 = (x[a, 0] - x[b, 0]) ** 2 + (x[a, 1] - x[b, 1]) ** 2 + (x[a, 2] - x[b, 2]) ** 2
                    if r2 < rc2:
                        total += 1
    return total
