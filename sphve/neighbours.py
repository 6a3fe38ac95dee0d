"""Cell list over a rank's owned + ghost particles as contiguous z-columns, for vectorised pair loops.

Particles are sorted by cell (z fastest) and by z inside each cell, so the 2k+1 cells of a column of
the stencil are one contiguous, z-sorted index range. A home cell (one holding owned particles)
visits the columns of its upper half stencil whole, its own column from the next particle on, and of
its lower half only the cells that hold no owned particle: each unordered pair with an owned
particle is then visited exactly once. For each particle and column a binary search trims the range
to the z-interval that can hold neighbours (about half the candidates are neighbours, instead of a
quarter), and the inner loop over the range is branch-free and contiguous, so LLVM vectorises it.
"""

import numpy as np
from numba import njit

from .kernel import pos


class CellGrid:
    """Regular grid of cells at least r_cut/k wide covering [lo, hi] (the subdomain plus its ghosts)."""

    def __init__(self, lo, hi, r_cut, k=2):
        lo = np.asarray(lo, dtype=np.float64)
        hi = np.asarray(hi, dtype=np.float64)
        self.k = k
        self.r_cut = float(r_cut)
        self.ncell = np.maximum(1, np.floor((hi - lo) / (r_cut / k)).astype(np.int64))
        self.lo = lo
        self.size = (hi - lo) / self.ncell

    @classmethod
    def around(cls, sub_lo, sub_hi, r_cut, k=2):
        """Grid whose cell faces fall on the subdomain's faces, with ghost cells out to r_cut beyond them.

        Cells then hold owned or ghost particles, not both, so no ghost particle starts pairs (in a
        grid that straddles the faces the ghosts of the mixed cells add ~10% of wasted pairs).
        """
        sub_lo = np.asarray(sub_lo, dtype=np.float64)
        sub_hi = np.asarray(sub_hi, dtype=np.float64)
        ext = sub_hi - sub_lo
        n_in = np.maximum(1, np.floor(ext / (r_cut / k))).astype(np.int64)
        size = np.maximum(ext / n_in, r_cut / k)  # never below r_cut/k (a sliver of a subdomain)
        m = np.ceil(r_cut / size - 1e-9).astype(np.int64)
        grid = cls.__new__(cls)
        grid.k = k
        grid.r_cut = float(r_cut)
        grid.size = size
        grid.lo = sub_lo - m * size
        grid.ncell = np.ceil((sub_hi + r_cut - grid.lo) / size - 1e-9).astype(np.int64)
        return grid

    def cell_index(self, x):
        """Flat cell index of each position (clamped to the grid), for cell-ordered storage."""
        c = np.clip(np.floor((x - self.lo) / self.size).astype(np.int64), 0, self.ncell - 1)
        return (c[:, 0] * self.ncell[1] + c[:, 1]) * self.ncell[2] + c[:, 2]

    def columns(self, x, idx, n_owned):
        """Sort the particles ``idx`` (rows of x; owned if idx < n_owned) into cells and columns.

        Returns a `Columns` whose ``perm`` maps sorted position to the row of x.
        """
        start, local = sort_cells(x, idx, self.lo, self.size, self.ncell)
        perm = idx[local]
        xs = np.ascontiguousarray(x[perm, 0])
        ys = np.ascontiguousarray(x[perm, 1])
        zs = np.ascontiguousarray(x[perm, 2])
        seg = column_segments(start, perm, n_owned, self.ncell, xs, ys, self.k)
        return Columns(start, perm, xs, ys, zs, seg)

    def sort_only(self, x, idx):
        """(start, perm) of the particles ``idx`` by cell, without columns (for the boundary pass)."""
        start, local = sort_cells(x, idx, self.lo, self.size, self.ncell)
        return start, idx[local]


class Columns:
    """Sorted positions (xs, ys, zs), the cell starts, perm (sorted -> row) and the home-cell segments."""

    def __init__(self, start, perm, xs, ys, zs, seg):
        self.start, self.perm, self.xs, self.ys, self.zs = start, perm, xs, ys, zs
        self.seg = seg  # (home, ptr, jb, je, own, x0, x1, y0, y1)

    def unsort(self, values, n_owned):
        """Rows < n_owned of a per-sorted-particle array, back in row order."""
        out = np.empty((n_owned,) + values.shape[1:], values.dtype)
        _unsort(values, self.perm, n_owned, out)
        return out


@njit(cache=True)
def _unsort(values, perm, n_owned, out):
    """out[perm[k]] = values[k] for the owned rows."""
    for k in range(perm.shape[0]):
        if perm[k] < n_owned:
            out[perm[k]] = values[k]


@njit(cache=True)
def sort_cells(x, idx, lo, size, ncell):
    """Counting sort of rows idx of x by cell (z fastest), then insertion sort by z inside each cell.

    Positions outside the grid are clamped to the edge cells. Returns (start, local order into idx).
    """
    n = idx.shape[0]
    nc = ncell[0] * ncell[1] * ncell[2]
    flat = np.empty(n, np.int64)
    count = np.zeros(nc + 1, np.int64)
    for i in range(n):
        f = 0
        for d in range(3):
            c = int(np.floor((x[idx[i], d] - lo[d]) / size[d]))
            if c < 0:
                c = 0
            elif c >= ncell[d]:
                c = ncell[d] - 1
            f = f * ncell[d] + c
        flat[i] = f
        count[f + 1] += 1
    for c in range(nc):
        count[c + 1] += count[c]
    fill = count[:nc].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        order[fill[flat[i]]] = i
        fill[flat[i]] += 1
    for c in range(nc):  # a handful per cell
        for a in range(count[c] + 1, count[c + 1]):
            p = order[a]
            zp = x[idx[p], 2]
            b = a
            while b > count[c] and x[idx[order[b - 1]], 2] > zp:
                order[b] = order[b - 1]
                b -= 1
            order[b] = p
    return count, order


@njit(cache=True)
def column_segments(start, perm, n_owned, ncell, xs, ys, k):
    """Per home cell, the contiguous column ranges its particles pair with (see the module docstring).

    Returns (home, ptr, jb, je, own, x0, x1, y0, y1): home cells, CSR pointers into the segments, each
    segment's sorted-index range, whether it is the home cell's own column (start after i), and the
    x/y bounding box of its particles (for the trim).
    """
    nx, ny, nz = ncell[0], ncell[1], ncell[2]
    nc = nx * ny * nz
    owned = np.zeros(nc, np.bool_)
    cx0 = np.full(nc, np.inf)
    cx1 = np.full(nc, -np.inf)
    cy0 = np.full(nc, np.inf)
    cy1 = np.full(nc, -np.inf)
    for c in range(nc):
        for q in range(start[c], start[c + 1]):
            if perm[q] < n_owned:
                owned[c] = True
            cx0[c] = min(cx0[c], xs[q])
            cx1[c] = max(cx1[c], xs[q])
            cy0[c] = min(cy0[c], ys[q])
            cy1[c] = max(cy1[c], ys[q])
    nhome = 0
    for c in range(nc):
        if owned[c]:
            nhome += 1
    w = 2 * k + 1
    cap = nhome * (w * w * (k + 1) + 1)
    home = np.empty(nhome, np.int64)
    ptr = np.zeros(nhome + 1, np.int64)
    jb = np.empty(cap, np.int64)
    je = np.empty(cap, np.int64)
    own = np.zeros(cap, np.bool_)
    bx0 = np.empty(cap)
    bx1 = np.empty(cap)
    by0 = np.empty(cap)
    by1 = np.empty(cap)
    m = 0
    h = 0
    for c in range(nc):
        if not owned[c]:
            continue
        cz = c % nz
        cy = (c // nz) % ny
        cx = c // (ny * nz)
        home[h] = c
        for ox in range(-k, k + 1):
            px = cx + ox
            if px < 0 or px >= nx:
                continue
            for oy in range(-k, k + 1):
                py = cy + oy
                if py < 0 or py >= ny:
                    continue
                base = (px * ny + py) * nz
                z0 = max(cz - k, 0)
                z1 = min(cz + k, nz - 1)
                forward = ox > 0 or (ox == 0 and oy > 0)
                mine = ox == 0 and oy == 0
                # whole column (upper half) or the own column from the home cell on
                if forward or mine:
                    zf = cz if mine else z0
                    if start[base + z1 + 1] > start[base + zf]:
                        jb[m] = start[base + zf]
                        je[m] = start[base + z1 + 1]
                        own[m] = mine
                        _box(m, base + zf, base + z1 + 1, start, cx0, cx1, cy0, cy1, bx0, bx1, by0, by1)
                        m += 1
                    if forward:
                        continue
                    z1 = cz - 1
                # lower half: runs of non-empty cells without owned particles
                zz = z0
                while zz <= z1:
                    if owned[base + zz] or start[base + zz] == start[base + zz + 1]:
                        zz += 1
                        continue
                    r0 = zz
                    while zz <= z1 and not owned[base + zz]:
                        zz += 1
                    jb[m] = start[base + r0]
                    je[m] = start[base + zz]
                    own[m] = False
                    _box(m, base + r0, base + zz, start, cx0, cx1, cy0, cy1, bx0, bx1, by0, by1)
                    m += 1
        h += 1
        ptr[h] = m
    return (home, ptr, jb[:m].copy(), je[:m].copy(), own[:m].copy(), bx0[:m].copy(), bx1[:m].copy(),
            by0[:m].copy(), by1[:m].copy())


@njit(inline="always", cache=True)
def _box(m, c0, c1, start, cx0, cx1, cy0, cy1, bx0, bx1, by0, by1):
    """x/y bounding box of the particles of cells c0..c1-1 into segment m."""
    bx0[m] = np.inf
    bx1[m] = -np.inf
    by0[m] = np.inf
    by1[m] = -np.inf
    for cc in range(c0, c1):
        if start[cc] < start[cc + 1]:
            bx0[m] = min(bx0[m], cx0[cc])
            bx1[m] = max(bx1[m], cx1[cc])
            by0[m] = min(by0[m], cy0[cc])
            by1[m] = max(by1[m], cy1[cc])


@njit(inline="always", cache=True)
def _lower_bound(z, lo, hi, v):
    """First index in [lo, hi) of the sorted z with z >= v."""
    while lo < hi:
        mid = (lo + hi) >> 1
        if z[mid] < v:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(inline="always", cache=True)
def segment_range(i, s, seg, xi, yi, zi, zs, rc2):
    """Sorted-index range [b, e) of segment s that can hold neighbours of particle i at (xi, yi, zi)."""
    b = i + 1 if seg[4][s] else seg[2][s]
    e = seg[3][s]
    if b >= e:
        return b, b
    gx = pos(seg[5][s] - xi) + pos(xi - seg[6][s])
    gy = pos(seg[7][s] - yi) + pos(yi - seg[8][s])
    w2 = rc2 - gx * gx - gy * gy
    if w2 <= 0.0:
        return b, b
    wz = np.sqrt(w2)
    b = _lower_bound(zs, b, e, zi - wz)
    return b, _lower_bound(zs, b, e, zi + wz)


@njit(cache=True)
def count_pairs(cols_start, xs, ys, zs, seg, r_cut):
    """Pairs closer than r_cut that one pair pass evaluates (the few ghost-ghost pairs of mixed cells too)."""
    rc2 = r_cut * r_cut
    home, ptr = seg[0], seg[1]
    total = 0
    for h in range(home.shape[0]):
        c = home[h]
        for i in range(cols_start[c], cols_start[c + 1]):
            for s in range(ptr[h], ptr[h + 1]):
                b, e = segment_range(i, s, seg, xs[i], ys[i], zs[i], zs, rc2)
                for j in range(b, e):
                    r2 = (xs[i] - xs[j]) ** 2 + (ys[i] - ys[j]) ** 2 + (zs[i] - zs[j]) ** 2
                    if r2 < rc2:
                        total += 1
    return total
