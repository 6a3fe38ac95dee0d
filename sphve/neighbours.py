"""Cell list over a rank's owned + ghost particles: linear-time neighbour candidates within r_cut."""

import numpy as np
from numba import njit


class CellGrid:
    """Regular grid of cells at least r_cut wide covering [lo, hi] (the subdomain plus its ghost layer)."""

    def __init__(self, lo, hi, r_cut):
        lo = np.asarray(lo, dtype=np.float64)
        hi = np.asarray(hi, dtype=np.float64)
        self.ncell = np.maximum(1, np.floor((hi - lo) / r_cut).astype(np.int64))
        self.lo = lo
        self.size = (hi - lo) / self.ncell

    def cell_index(self, x):
        """Flat cell index of each position (clamped to the grid), for cell-ordered storage."""
        c = np.clip(np.floor((x - self.lo) / self.size).astype(np.int64), 0, self.ncell - 1)
        return (c[:, 0] * self.ncell[1] + c[:, 1]) * self.ncell[2] + c[:, 2]

    def build(self, x):
        """Sort particle indices by cell; returns (start, order, cell) arrays for the pair kernels."""
        return build_cells(x, self.lo, self.size, self.ncell)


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


@njit(cache=True)
def count_pairs(n_owned, x, start, order, cell, ncell, r_cut):
    """Number of ordered pairs (i owned, j != i) closer than r_cut: the work of one pair pass."""
    rc2 = r_cut * r_cut
    nx, ny, nz = ncell[0], ncell[1], ncell[2]
    total = 0
    for i in range(n_owned):
        for cx in range(max(cell[i, 0] - 1, 0), min(cell[i, 0] + 2, nx)):
            for cy in range(max(cell[i, 1] - 1, 0), min(cell[i, 1] + 2, ny)):
                for cz in range(max(cell[i, 2] - 1, 0), min(cell[i, 2] + 2, nz)):
                    f = (cx * ny + cy) * nz + cz
                    for k in range(start[f], start[f + 1]):
                        j = order[k]
                        r2 = (x[i, 0] - x[j, 0]) ** 2 + (x[i, 1] - x[j, 1]) ** 2 + (x[i, 2] - x[j, 2]) ** 2
                        if r2 < rc2 and j != i:
                            total += 1
    return total
