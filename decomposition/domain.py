"""Cartesian domain decomposition: process grid, subdomain boxes, periodic wrapping, ownership, images."""

import numpy as np
from mpi4py import MPI

from . import reduce
from .balance import balanced_edges, rank_loads
from .layout import AXES, DecompositionError, check_dims, choose_dims
from .shear import LeesEdwards
from .stats import CommStats

__all__ = ["Decomposition", "DecompositionError"]


def _vec3(name, value):
    """A length-3 float64 array from a sequence, or DecompositionError."""
    a = np.array(value, dtype=np.float64).reshape(-1)
    if a.shape != (3,):
        raise DecompositionError(f"{name} must have 3 entries, got {a.shape[0]}")
    return a


class Decomposition:
    """Cartesian decomposition of a global box [lo, hi) over an explicit communicator; with ``shear`` (a
    `LeesEdwards`), the images across its gradient boundary slide along its flow direction."""

    def __init__(self, comm, lo, hi, periodic, ghost_width, layout="auto", dims=None, shear=None):
        self.lo = _vec3("lo", lo)
        self.hi = _vec3("hi", hi)
        if len(periodic) != 3:
            raise DecompositionError(f"periodic must have 3 entries, got {len(periodic)}")
        self.periodic = tuple(bool(p) for p in periodic)
        self.length = self.hi - self.lo
        for i in range(3):
            if not self.length[i] > 0:
                raise DecompositionError(
                    f"direction {AXES[i]}: hi {self.hi[i]:g} must exceed lo {self.lo[i]:g}")
        self.ghost_width = float(ghost_width)
        if not self.ghost_width > 0:
            raise DecompositionError(f"ghost_width must be positive, got {ghost_width}")
        if shear is not None and not isinstance(shear, LeesEdwards):
            raise DecompositionError(f"shear must be a LeesEdwards or None, got {shear!r}")
        self.shear = shear
        self.time = 0.0  # the clock of the Lees-Edwards offset (set_time)
        if shear is not None:
            for d in (shear.flow, shear.gradient):
                if not self.periodic[d]:
                    raise DecompositionError(f"Lees-Edwards needs direction {AXES[d]} periodic")
            grid = self._sheared_dims(comm.Get_size(), layout, dims)
        else:
            grid = choose_dims(comm.Get_size(), self.length, self.ghost_width, layout, dims)
        check_dims(grid, self.length, self.periodic, self.ghost_width)

        self.comm = comm.Create_cart(grid, periods=list(self.periodic), reorder=False)
        self.stats = CommStats()  # what this rank sends, for the communication model
        self.dims = tuple(int(d) for d in grid)
        self.rank = self.comm.Get_rank()
        self.size = self.comm.Get_size()
        self.coords = tuple(int(c) for c in self.comm.Get_coords(self.rank))
        # Subdomain edges per direction; the outer edges are lo and hi exactly so ownership never leaks.
        self.set_edges([self.lo[i] + self.length[i] * (np.arange(self.dims[i] + 1) / self.dims[i])
                        for i in range(3)])
        self._rank_of = np.empty(self.dims, dtype=np.int64)
        for c in np.ndindex(*self.dims):
            self._rank_of[c] = self.comm.Get_cart_rank(list(c))

    def set_edges(self, edges):
        """Use these subdomain edges (one increasing array of dims[i] + 1 entries per direction; the outer
        ones are set to lo and hi exactly so ownership never leaks). Every rank must pass the same edges;
        rows then belong to new owners: migrate them. Raises DecompositionError for edges closer than
        ghost_width (a halo reaches only the neighbouring subdomain)."""
        new = []
        for i in range(3):
            e = np.array(edges[i], dtype=np.float64).reshape(-1)
            if e.shape[0] != self.dims[i] + 1:
                raise DecompositionError(f"direction {AXES[i]}: {e.shape[0]} edges for {self.dims[i]} ranks "
                                         f"(need {self.dims[i] + 1})")
            e[0], e[-1] = self.lo[i], self.hi[i]
            width = np.diff(e)
            if self.dims[i] > 1 and not np.all(width >= self.ghost_width * (1.0 - 1e-12)):
                raise DecompositionError(
                    f"direction {AXES[i]}: edges {e.tolist()} give a subdomain {width.min():g} wide, "
                    f"thinner than ghost_width {self.ghost_width:g}")
            new.append(e)
        self.edges = new
        self.sub_lo = np.array([self.edges[i][self.coords[i]] for i in range(3)])
        self.sub_hi = np.array([self.edges[i][self.coords[i] + 1] for i in range(3)])

    def _sheared_dims(self, size, layout, dims):
        """A process grid that leaves the flow direction whole (see `shear`); explicit dims that split it
        are refused."""
        f = self.shear.flow
        if dims is not None:
            grid = choose_dims(size, self.length, self.ghost_width, layout, dims)
            if grid[f] != 1:
                raise DecompositionError(f"Lees-Edwards: dims {list(grid)} split the flow direction "
                                         f"{AXES[f]}; it must stay whole (dims[{f}] = 1)")
            return grid
        if layout == "box":
            return list(MPI.Compute_dims(size, [1 if i == f else 0 for i in range(3)]))
        pinned = self.length.copy()
        pinned[f] = 0.0  # too thin to split: auto and slab choose among the other two directions
        grid = choose_dims(size, pinned, self.ghost_width, layout, None)
        if grid[f] != 1:
            raise DecompositionError(f"Lees-Edwards: {size} ranks cannot be laid out without splitting the "
                                     f"flow direction {AXES[f]}")
        return grid

    def set_time(self, t):
        """The time of the Lees-Edwards offset (rate L_g t along the flow); the same t on every rank."""
        self.time = float(t)

    def shear_offset(self):
        """The current Lees-Edwards image offset along the flow (0 without shear)."""
        return self.shear.offset(self.length, self.time) if self.shear is not None else 0.0

    def loads(self, weight):
        """Every rank's summed per-row ``weight``, in rank order on every rank (one Allgather)."""
        return rank_loads(self, weight)

    def balance(self, x, weight=None, relax=1.0):
        """Move the edges towards equal load of the rows at ``x`` with per-row ``weight`` (default 1 per
        row; `balance.balanced_edges`); returns the rank loads (rank order) before the move. Collective;
        migrate the rows afterwards."""
        w = np.ones(len(x)) if weight is None else weight
        loads = self.loads(w)
        self.set_edges(balanced_edges(self, x, w, relax))
        return loads

    def __repr__(self):
        return (f"Decomposition(dims={self.dims}, coords={self.coords}, sub_lo={self.sub_lo.tolist()}, "
                f"sub_hi={self.sub_hi.tolist()}, periodic={self.periodic}, ghost_width={self.ghost_width:g})")

    # --- geometry -------------------------------------------------------------------------------------------

    def _wrap_column(self, col, i):
        """Wrap one periodic coordinate column into [lo_i, hi_i) in place, touching only rows outside."""
        lo, hi, length = self.lo[i], self.hi[i], self.length[i]
        out = (col < lo) | (col >= hi)
        if out.any():
            y = lo + np.mod(col[out] - lo, length)
            y[y >= hi] = lo  # round-off: mod can return exactly L, or lo + (L - tiny) can round up to hi
            col[out] = y

    def wrap(self, x, v=None):
        """Wrap the periodic coordinates of an (N, 3) float64 array into [lo, hi), in place; returns x.

        With a shear, a row that crosses the gradient boundary k times also moves by -k offset along the
        flow and its velocity row in ``v`` (N, 3; in place) by -k jump; rows crossing without a ``v`` given
        raise DecompositionError (their velocity would be wrong)."""
        if x.ndim != 2 or x.shape[1] != 3:
            raise DecompositionError(f"positions must be (N, 3), got {x.shape}")
        if self.shear is not None:
            self._shear_wrap(x, v)
        for i in range(3):
            if self.periodic[i]:
                self._wrap_column(x[:, i], i)
        return x

    def _shear_wrap(self, x, v):
        """The gradient coordinate's crossings, with their flow shift and velocity jump (see `wrap`)."""
        sh = self.shear
        g, f = sh.gradient, sh.flow
        col = x[:, g]
        out = np.flatnonzero((col < self.lo[g]) | (col >= self.hi[g]))
        if not out.size:
            return
        if v is None:
            raise DecompositionError(f"{out.size} row(s) crossed the Lees-Edwards boundary of direction "
                                     f"{AXES[g]}, but no velocity was given to take the jump")
        k = np.floor((col[out] - self.lo[g]) / self.length[g])
        x[out, g] -= k * self.length[g]
        x[out, f] -= k * self.shear_offset()
        v[out, f] -= k * sh.jump(self.length)

    def owner(self, x):
        """Cart rank owning each position; periodic coordinates are wrapped, others clamped to edge ranks."""
        x = np.asarray(x, dtype=np.float64)
        if self.shear is not None:
            g = self.shear.gradient
            if ((x[:, g] < self.lo[g]) | (x[:, g] >= self.hi[g])).any():
                x = self.wrap(x.copy(), np.zeros_like(x))  # the owner of the sheared image
        cell = []
        for i in range(3):
            col = x[:, i]
            if self.periodic[i] and ((col < self.lo[i]) | (col >= self.hi[i])).any():
                col = col.copy()
                self._wrap_column(col, i)
            c = np.searchsorted(self.edges[i], col, side="right") - 1
            np.clip(c, 0, self.dims[i] - 1, out=c)
            cell.append(c)
        return self._rank_of[cell[0], cell[1], cell[2]]

    def image_shift(self, direction, sign):
        """(position_shift, velocity_shift) of an image crossing the periodic boundary of ``direction``.

        sign=+1 places the copy at x + L e_d, sign=-1 at x - L e_d; across the shear's gradient boundary the
        copy also slides by sign * offset along the flow (wrap its flow coordinate afterwards: `wrap_flow`)
        and moves with sign * jump along it.
        """
        if sign not in (1, -1):
            raise DecompositionError(f"sign must be +1 or -1, got {sign}")
        position_shift = np.zeros(3)
        position_shift[direction] = sign * self.length[direction]
        velocity_shift = np.zeros(3)
        sh = self.shear
        if sh is not None and direction == sh.gradient:
            position_shift[sh.flow] = sign * self.shear_offset()
            velocity_shift[sh.flow] = sign * sh.jump(self.length)
        return position_shift, velocity_shift

    def wrap_flow(self, x):
        """Wrap the flow coordinate of sheared image rows (N, 3) into [lo, hi) in place (if sheared)."""
        if self.shear is not None and len(x):
            self._wrap_column(x[:, self.shear.flow], self.shear.flow)
        return x

    def stage_order(self):
        """The directions in the order a halo exchanges them: the shear's gradient direction first (its images
        slide along the flow, whose own images must then include them), else x, y, z."""
        if self.shear is None:
            return (0, 1, 2)
        g = self.shear.gradient
        return (g,) + tuple(d for d in range(3) if d != g)

    # --- reductions and gathers ---------------------------------------------------------------------------

    def sum(self, buf):
        """Element-wise Allreduce SUM of a numpy array of any shape; returns a new array."""
        with self.stats.collective(np.asarray(buf).nbytes, self.comm):
            return reduce.allreduce_sum(self.comm, buf)

    def min(self, value):
        """Global minimum of a float."""
        with self.stats.collective(8, self.comm):
            return float(reduce.allreduce_scalar(self.comm, value, MPI.MIN))

    def max(self, value):
        """Global maximum of a float."""
        with self.stats.collective(8, self.comm):
            return float(reduce.allreduce_scalar(self.comm, value, MPI.MAX))

    def max_int(self, value):
        """Global maximum of an integer, in int64."""
        with self.stats.collective(8, self.comm):
            return int(reduce.allreduce_scalar(self.comm, value, MPI.MAX, dtype=np.int64))

    def max_each(self, buf):
        """Element-wise global maximum of a float array (several maxima in one Allreduce)."""
        with self.stats.collective(np.asarray(buf).nbytes, self.comm):
            return reduce.allreduce_max(self.comm, buf)

    def allgather_rows(self, row):
        """Every rank's float row stacked in rank order (size, len) on every rank (one Allgather)."""
        with self.stats.collective(np.asarray(row).nbytes, self.comm):
            return reduce.allgather_rows(self.comm, row)

    def first_message(self, message):
        """The message (a str, or None) of the lowest rank that has one, on every rank (collective)."""
        return reduce.first_message(self.comm, message)

    def barrier(self):
        """Wait for every rank (e.g. after rank 0 made an output directory)."""
        self.comm.Barrier()

    def sum_int(self, value):
        """Global sum of an integer, in int64."""
        with self.stats.collective(8, self.comm):
            return int(reduce.allreduce_scalar(self.comm, value, MPI.SUM, dtype=np.int64))

    def offsets(self, n_local):
        """(offset of this rank's first row, global row count) for rank-ordered output."""
        with self.stats.collective(16, self.comm):
            return reduce.offsets(self.comm, n_local)

    def gather_rows(self, arr, root=0):
        """Every rank's (n_local, ...) rows concatenated in rank order on ``root``; None elsewhere."""
        with self.stats.collective(np.asarray(arr).nbytes, self.comm):
            return reduce.gather_rows(self.comm, arr, root)
