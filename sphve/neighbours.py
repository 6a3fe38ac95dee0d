"""Cell list over a rank's owned + ghost particles: each unordered pair within r_cut is visited once.

Cells are r_cut/k wide (k = 2 by default) and a half stencil of neighbouring cells, pruned to the
cells that can hold a partner within r_cut, gives the list of cell pairs a pass visits, so a pair
pass does about half the work of a gather loop and tests ~1.7 times fewer candidates than 27 cells
of r_cut.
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

    def build(self, x, n_owned):
        """Sort particles by cell; return the cell list (start, order) and the cell pairs to visit."""
        start, order = build_cells(x, self.lo, self.size, self.ncell)
        return start, order, cell_pairs(start, order, n_owned, self.ncell, self.stencil)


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
    flat = np.empty(n, np.int64)
    count = np.zeros(nc + 1, np.int64)
    for i in range(n):
        f = 0
        for d in range(3):
            c = int(np.floor((x[i, d] - lo[d]) / size[d]))
            if c < 0:
                c = 0
            elif c >= ncell[d]:
                c = ncell[d] - 1
            f = f * ncell[d] + c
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
    return count, order


@njit(cache=True)
def cell_pairs(start, order, n_owned, ncell, stencil):
    """Pairs of cells (c1, c2) whose particle pairs a pass must visit, each unordered pair exactly once.

    A cell with owned particles is paired with itself, with the cells of the upper half stencil and
    with the ghost-only cells of the lower half stencil; ghost-only cells start no pairs, so pairs of
    two ghosts are mostly never tested. Row (c, c) means "pairs inside c".
    """
    nc = start.shape[0] - 1
    owned = np.zeros(nc, np.bool_)
    for c in range(nc):
        for k in range(start[c], start[c + 1]):
            if order[k] < n_owned:
                owned[c] = True
                break
    nst = stencil.shape[0]
    out = np.empty((nc * (2 * nst + 1), 2), np.int32)
    m = 0
    nx, ny, nz = ncell[0], ncell[1], ncell[2]
    for c in range(nc):
        if not owned[c] or start[c] == start[c + 1]:
            continue
        cz = c % nz
        cy = (c // nz) % ny
        cx = c // (ny * nz)
        out[m, 0] = c
        out[m, 1] = c
        m += 1
        for sgn in (1, -1):
            for s in range(nst):
                px = cx + sgn * stencil[s, 0]
                py = cy + sgn * stencil[s, 1]
                pz = cz + sgn * stencil[s, 2]
                if px < 0 or px >= nx or py < 0 or py >= ny or pz < 0 or pz >= nz:
                    continue
                c2 = (px * ny + py) * nz + pz
                if start[c2] == start[c2 + 1] or (sgn < 0 and owned[c2]):
                    continue
                out[m, 0] = c
                out[m, 1] = c2
                m += 1
    return out[:m].copy()


@njit(cache=True)
def count_pairs(n_owned, x, start, order, pairs, r_cut):
    """Unordered pairs closer than r_cut with at least one owned particle: the work of one pair pass."""
    rc2 = r_cut * r_cut
    total = 0
    for p in range(pairs.shape[0]):
        c1, c2 = pairs[p, 0], pairs[p, 1]
        for ia in range(start[c1], start[c1 + 1]):
            a = order[ia]
            for ib in range(ia + 1 if c1 == c2 else start[c2], start[c2 + 1]):
                b = order[ib]
                if a >= n_owned and b >= n_owned:
                    continue
                r2 = (x[a, 0] - x[b, 0]) ** 2 + (x[a, 1] - x[b, 1]) ** 2 + (x[a, 2] - x[b, 2]) ** 2
                if r2 < rc2:
                    total += 1
    return total
