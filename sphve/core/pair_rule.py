"""Each owned-ghost pair evaluated on one rank only: the half-stencil rule on one global cell grid.

When every rank's cell grid is a piece of one global grid (the same cell size per axis, subdomain faces
on cell faces), a pair of particles in cells offset by o on one rank sits at -o on the other, so the
half stencil (upper half and own column only, `neighbours.home_segments`) visits it on exactly one side.
The ghost's share of the pair sums then travels home through the halo's reverse exchange (`Halo.put`).
Cells are assigned from integer cell coordinates carried from the owner (as cell-centre positions, so
the periodic shifts of the halo move them whole cells), not from the ghosts' shifted positions, whose
rounding could put one particle in different cells on the two sides. A Lees-Edwards image slides along
the flow by a fraction of a cell, so the pairs across the sheared face keep the rule of both sides (each
rank evaluates them, places those images by their positions and drops their shares), while the rest of
a sheared box follows the rule. A grid that load balancing has cut off the cells keeps the rule of both
sides everywhere.
"""

import numpy as np

#: Relative tolerance of "the same cell size" and "a face on a cell face" across ranks.
ALIGN_TOL = 1e-9


class OncePairs:
    """The global cell grid of a decomposition: origin ``lo``, cell ``size`` per axis, this rank's owned
    cells [g_lo, g_hi) in global indices, and whether owned rows are clamped into them at each face."""

    def __init__(self, lo, size, g_lo, g_hi, clamp_lo, clamp_hi, sheared=None, n_sheared=0):
        self.lo, self.size = lo, size
        self.g_lo, self.g_hi = g_lo, g_hi
        self.clamp_lo, self.clamp_hi = clamp_lo, clamp_hi
        self.sheared, self.n_sheared = sheared, n_sheared  # the gradient axis and its global cell count

    @classmethod
    def for_grid(cls, decomp, grid):
        """The rule for this rank's ``grid`` (a `neighbours.CellGrid.around` its subdomain), or None where
        the ranks' grids are not one global grid. Collective."""
        size = np.asarray(grid.size, dtype=np.float64)
        f_lo = (decomp.sub_lo - decomp.lo) / size
        f_hi = (decomp.sub_hi - decomp.lo) / size
        off = max(np.abs(f_lo - np.rint(f_lo)).max(), np.abs(f_hi - np.rint(f_hi)).max())
        # one reduction: the largest cell size, the largest negated (the smallest), the worst misalignment
        worst = decomp.max_each(np.concatenate([size, -size, [off]]))
        smax, smin = worst[:3], -worst[3:6]
        if worst[6] > 1e-6 or np.any(smax - smin > ALIGN_TOL * smax):
            return None
        g_lo = np.rint((decomp.sub_lo - decomp.lo) / smax).astype(np.int64)
        g_hi = np.rint((decomp.sub_hi - decomp.lo) / smax).astype(np.int64)
        periodic = np.asarray(decomp.periodic)
        coords, dims = np.asarray(decomp.coords), np.asarray(decomp.dims)
        # a face with a neighbour (another rank or a periodic image) is shared: clamp owned rows inside it
        g = decomp.shear.gradient if decomp.shear is not None else None
        n_g = int(np.rint(decomp.length[g] / smax[g])) if g is not None else 0
        return cls(np.asarray(decomp.lo, dtype=np.float64), smax, g_lo, g_hi,
                   periodic | (coords > 0), periodic | (coords < dims - 1), g, n_g)

    def centres(self, x):
        """The centre of each owned row's global cell (N, 3), its cell clamped into this rank's owned cells
        at shared faces: a row on a face within rounding then sits in one cell on every rank."""
        c = np.floor((np.asarray(x) - self.lo) / self.size).astype(np.int64)
        c = np.where(self.clamp_lo, np.maximum(c, self.g_lo), c)
        c = np.where(self.clamp_hi, np.minimum(c, self.g_hi - 1), c)
        return self.lo + (c + 0.5) * self.size

    def place(self, x_ext, keys):
        """(keys, both) for `neighbours.CellGrid.columns` from the ghost-extended positions and centres:
        under Lees-Edwards shear the images across the sheared face (their centre beyond the box along the
        gradient) are placed by their positions and flagged in ``both`` (their pairs stay on both sides);
        without shear ``both`` is None."""
        if self.sheared is None:
            return keys, None
        g = self.sheared
        cell = np.floor((keys[:, g] - self.lo[g]) / self.size[g])
        both = (cell < 0) | (cell >= self.n_sheared)
        keys[both] = x_ext[both]
        return keys, both
