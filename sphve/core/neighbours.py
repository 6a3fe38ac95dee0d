"""Cell list over a rank's owned + ghost particles as contiguous z-columns, for vectorised pair loops.

Particles are sorted by cell (z fastest) and by z inside each cell, so the 2k+1 cells of a column of the
stencil are one contiguous, z-sorted index range. A home cell (one holding owned particles) visits the
columns of its upper half stencil whole, its own column from the next particle on, and of its lower half
only the cells that hold no owned particle: each unordered pair with an owned particle is then visited
exactly once. Under the owned-ghost rule (`pair_rule`, ``once``) the lower half is skipped whole: the
rank across the face visits those pairs, and the ghosts' sums go home. For each particle and column a
binary search trims the range to the z-interval that can hold neighbours (about half the candidates are
neighbours, instead of a quarter), and the inner loop over the range is branch-free and contiguous, so
LLVM vectorises it.
"""

from collections import namedtuple

import numpy as np
from numba import njit, prange

from .kernel import pos

#: The cell table the pair kernels read: cell starts in sorted order, whether a cell holds an owned
#: particle, the x/y bounding box of each cell's particles (4 rows: x0, x1, y0, y1), the home cells (those
#: with owned particles), the grid shape, the stencil half-width k (cells of at least r_cut/k) and ``once``:
#: whether the pass follows the owned-ghost rule of `pair_rule` (each pair with a ghost on one rank only),
#: and ``twice``: the cells (one flag each; none: an empty array) whose ghosts' pairs both of their ranks
#: evaluate under that rule (the Lees-Edwards images, `pair_rule.OncePairs.place`).
CellTable = namedtuple("CellTable", "start owned box home ncell k once twice")
#: Sorted particle coordinates, one array per axis.
Positions = namedtuple("Positions", "xs ys zs")


class CellGrid:
    """Regular grid of ``ncell`` cells of ``size`` (each at least r_cut/k) from ``lo``."""

    def __init__(self, lo, size, ncell, r_cut, k=2):
        self.lo = np.asarray(lo, dtype=np.float64)
        self.size = np.asarray(size, dtype=np.float64)
        self.ncell = np.asarray(ncell, dtype=np.int64)
        self.r_cut = float(r_cut)
        self.k = k
        if np.any(self.size < self.r_cut / k * (1 - 1e-12)):
            raise ValueError(f"cells of {self.size} are narrower than r_cut/k = {self.r_cut / k:g}")

    @classmethod
    def covering(cls, lo, hi, r_cut, k=2):
        """Cells as small as r_cut/k allows that tile [lo, hi] exactly."""
        lo = np.asarray(lo, dtype=np.float64)
        hi = np.asarray(hi, dtype=np.float64)
        ncell = np.maximum(1, np.floor((hi - lo) / (r_cut / k)).astype(np.int64))
        return cls(lo, (hi - lo) / ncell, ncell, r_cut, k)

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
        lo = sub_lo - np.ceil(r_cut / size - 1e-9) * size
        ncell = np.ceil((sub_hi + r_cut - lo) / size - 1e-9).astype(np.int64)
        return cls(lo, size, ncell, r_cut, k)

    def cell_index(self, x):
        """Flat cell index of each position (clamped to the grid), for cell-ordered storage."""
        c = np.clip(np.floor((x - self.lo) / self.size).astype(np.int64), 0, self.ncell - 1)
        return (c[:, 0] * self.ncell[1] + c[:, 1]) * self.ncell[2] + c[:, 2]

    def columns(self, x, n_owned, place=None):
        """Sort all rows of x (owned if row < n_owned) into cells and columns; see `Columns`.

        ``place`` = (keys, both) from `pair_rule.OncePairs.place` switches the pair passes to the owned-ghost
        rule (``CellTable.once``): the keys (ghost-extended positions, cell centres) place the rows in
        cells instead of x, and ``both`` (a flag per row, or None) marks the ghosts that keep the rule of
        both sides.
        """
        n = x.shape[0]
        perm = np.empty(n, np.int64)
        keys, both = (x, None) if place is None else place
        start = sort_cells(keys, x, self.lo, self.size, self.ncell, np.empty(n, np.int64), perm)
        xs, ys, zs = np.empty(n), np.empty(n), np.empty(n)
        _gather_positions(x, perm, xs, ys, zs)
        return Columns(start, perm, xs, ys, zs, self.ncell, self.k, n_owned, place is not None, both)


class Columns:
    """Sorted positions (xs, ys, zs), perm (sorted -> row) and the cell table the pair kernels read.

    ``table`` is the `CellTable`; each kernel derives a home cell's column segments from it on the fly
    (`home_segments`), so no per-segment table is stored. ``pos`` holds xs, ys, zs as `Positions`.
    """

    def __init__(self, start, perm, xs, ys, zs, ncell, k, n_owned, once=False, both=None):
        self.start, self.perm, self.xs, self.ys, self.zs = start, perm, xs, ys, zs
        self.n_owned = n_owned
        self.both = both
        owned, box, home = cell_table(start, perm, n_owned, xs, ys)
        twice = np.zeros(0, np.bool_) if both is None else _cells_holding(start, perm, both)
        self.table = CellTable(start, owned, box, home, ncell, k, bool(once), twice)
        self.pos = Positions(xs, ys, zs)

    def select(self, keep):
        """The columns of the sorted particles with keep[k] true (e.g. the fluid only).

        Selection keeps the cell order and the z order inside each cell, so no new sort is needed.
        """
        count = np.concatenate(([0], np.cumsum(keep)))
        t = self.table
        return Columns(count[t.start], self.perm[keep], self.xs[keep], self.ys[keep], self.zs[keep], t.ncell,
                       t.k, self.n_owned, t.once, self.both)

    def unsort(self, values):
        """Owned rows of a per-sorted-particle array, back in row order."""
        out = np.empty((self.n_owned,) + values.shape[1:], values.dtype)
        _unsort(values, self.perm, self.n_owned, out)
        return out


@njit(cache=True, parallel=True)
def _cells_holding(start, perm, flag):
    """Per cell: whether it holds a row with flag[row] set."""
    nc = start.shape[0] - 1
    out = np.zeros(nc, np.bool_)
    for c in prange(nc):
        for q in range(start[c], start[c + 1]):
            if flag[perm[q]]:
                out[c] = True
                break
    return out


@njit(cache=True, parallel=True)
def _gather_positions(x, perm, xs, ys, zs):
    """Sorted coordinate columns: xs[k] = x[perm[k], 0], ..."""
    for k in prange(perm.shape[0]):
        xs[k] = x[perm[k], 0]
        ys[k] = x[perm[k], 1]
        zs[k] = x[perm[k], 2]


@njit(cache=True, parallel=True)
def _unsort(values, perm, n_owned, out):
    """out[perm[k]] = values[k] for the owned rows (perm is one-to-one: no write conflicts)."""
    for k in prange(perm.shape[0]):
        if perm[k] < n_owned:
            out[perm[k]] = values[k]


@njit(cache=True)
def sort_cells(keys, x, lo, size, ncell, flat, order):
    """Counting sort of the rows by the cell of ``keys`` (z fastest), then insertion sort by the z of x
    inside each cell (keys is x itself, or cell centres under the owned-ghost rule).

    Positions outside the grid are clamped to the edge cells. Fills ``order`` (sorted -> row) using
    the scratch ``flat``; returns the cell starts.
    """
    n = x.shape[0]
    nc = ncell[0] * ncell[1] * ncell[2]
    count = np.zeros(nc + 1, np.int64)
    for i in range(n):
        f = 0
        for d in range(3):
            c = int(np.floor((keys[i, d] - lo[d]) / size[d]))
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
    for i in range(n):
        order[fill[flat[i]]] = i
        fill[flat[i]] += 1
    _sort_within_cells(x, count, order)
    return count


@njit(cache=True, parallel=True)
def _sort_within_cells(x, count, order):
    """Insertion sort by z of each cell's few particles (cells are independent: one thread each)."""
    for c in prange(count.shape[0] - 1):
        for a in range(count[c] + 1, count[c + 1]):
            p = order[a]
            zp = x[p, 2]
            b = a
            while b > count[c] and x[order[b - 1], 2] > zp:
                order[b] = order[b - 1]
                b -= 1
            order[b] = p


@njit(cache=True, parallel=True)
def cell_table(start, perm, n_owned, xs, ys):
    """Per cell: holds an owned particle?, the x/y bounding box of its particles; and the home cells."""
    nc = start.shape[0] - 1
    owned = np.zeros(nc, np.bool_)
    box = np.empty((4, nc))
    for c in prange(nc):
        box[0, c] = np.inf
        box[1, c] = -np.inf
        box[2, c] = np.inf
        box[3, c] = -np.inf
        for q in range(start[c], start[c + 1]):
            if perm[q] < n_owned:
                owned[c] = True
            box[0, c] = min(box[0, c], xs[q])
            box[1, c] = max(box[1, c], xs[q])
            box[2, c] = min(box[2, c], ys[q])
            box[3, c] = max(box[3, c], ys[q])
    nhome = 0
    for c in range(nc):
        if owned[c]:
            nhome += 1
    home = np.empty(nhome, np.int64)
    h = 0
    for c in range(nc):
        if owned[c]:
            home[h] = c
            h += 1
    return owned, box, home


@njit(inline="always", cache=True)
def new_segments(k):
    """Scratch arrays for the segments of one home cell: (jb, je, own, x0, x1, y0, y1)."""
    w = 2 * k + 1
    cap = w * w * (k + 1) + 1  # 25 columns, at most k + 1 runs in a lower-half column
    return (np.empty(cap, np.int64), np.empty(cap, np.int64), np.empty(cap, np.bool_), np.empty(cap),
            np.empty(cap), np.empty(cap), np.empty(cap))


@njit(inline="always", cache=True)
def home_segments(c, table, seg):
    """Fill ``seg`` with the column segments of home cell c (see the module docstring); returns their count.

    Upper-half columns (ox, oy) > (0, 0) are whole (cells cz-k..cz+k), the own column runs from the
    home cell on (from the next particle: ``own``), and lower-half columns keep only the runs of
    non-empty cells without owned particles. Each segment carries the x/y box of its particles.
    """
    start, owned, box, ncell, k = table.start, table.owned, table.box, table.ncell, table.k
    once, twice = table.once, table.twice
    nx, ny, nz = ncell[0], ncell[1], ncell[2]
    cz = c % nz
    cy = (c // nz) % ny
    cx = c // (ny * nz)
    m = 0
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
            if forward or mine:
                zf = cz if mine else z0
                if start[base + z1 + 1] > start[base + zf]:
                    m = _add_segment(seg, m, base + zf, base + z1 + 1, mine, start, box)
                if forward:
                    continue
                z1 = cz - 1
            if once and twice.shape[0] == 0:
                continue  # the owned-ghost rule: the rank across the face visits the lower half
            zz = z0
            while zz <= z1:
                # ghost cells only; under the rule only those whose pairs both ranks evaluate
                skip = owned[base + zz] or start[base + zz] == start[base + zz + 1]
                if skip or (once and not twice[base + zz]):
                    zz += 1
                    continue
                r0 = zz
                while zz <= z1 and not owned[base + zz] and (not once or twice[base + zz]):
                    zz += 1
                m = _add_segment(seg, m, base + r0, base + zz, False, start, box)
    return m


@njit(inline="always", cache=True)
def _add_segment(seg, m, c0, c1, own, start, box):
    """Segment m = the particles of cells c0..c1-1, with their x/y box; returns m + 1."""
    seg[0][m] = start[c0]
    seg[1][m] = start[c1]
    seg[2][m] = own
    x0 = y0 = np.inf
    x1 = y1 = -np.inf
    for cc in range(c0, c1):
        if start[cc] < start[cc + 1]:
            x0 = min(x0, box[0, cc])
            x1 = max(x1, box[1, cc])
            y0 = min(y0, box[2, cc])
            y1 = max(y1, box[3, cc])
    seg[3][m] = x0
    seg[4][m] = x1
    seg[5][m] = y0
    seg[6][m] = y1
    return m + 1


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
    b = i + 1 if seg[2][s] else seg[0][s]
    e = seg[1][s]
    if b >= e:
        return b, b
    gx = pos(seg[3][s] - xi) + pos(xi - seg[4][s])
    gy = pos(seg[5][s] - yi) + pos(yi - seg[6][s])
    w2 = rc2 - gx * gx - gy * gy
    if w2 <= 0.0:
        return b, b
    wz = np.sqrt(w2)
    b = _lower_bound(zs, b, e, zi - wz)
    return b, _lower_bound(zs, b, e, zi + wz)


@njit(cache=True)
def count_pairs(table, pos, r_cut):
    """Pairs closer than r_cut that one pair pass evaluates (each with an owned particle, except the rare
    ghost-ghost pairs of a cell that holds both)."""
    xs, ys, zs = pos.xs, pos.ys, pos.zs
    rc2 = r_cut * r_cut
    home = table.home
    seg = new_segments(table.k)
    total = 0
    for h in range(home.shape[0]):
        c = home[h]
        ns = home_segments(c, table, seg)
        for i in range(table.start[c], table.start[c + 1]):
            for s in range(ns):
                b, e = segment_range(i, s, seg, xs[i], ys[i], zs[i], zs, rc2)
                for j in range(b, e):
                    r2 = (xs[i] - xs[j]) ** 2 + (ys[i] - ys[j]) ** 2 + (zs[i] - zs[j]) ** 2
                    if r2 < rc2:
                        total += 1
    return total
