"""Ghost layer built dimension by dimension, with recorded send lists that refresh (get) and reduce (put)."""

from copy import copy as shallow_copy
from dataclasses import dataclass

import numpy as np
from mpi4py import MPI

from ._buffers import byte_rows, pack_rows, row_bytes, unpack_rows
from .layout import DecompositionError

KINDS = ("scalar", "position", "velocity")
_TAG = 7300  # base tag of halo messages; stage s uses _TAG + 2 s (counts) and _TAG + 2 s + 1 (data)


@dataclass
class _Stage:
    """One ghost exchange: rows ``send`` (of the extended set so far) go to ``dest``, ``count`` rows come
    from ``source`` and are appended at row ``start``; ``shifted`` rows get the periodic image shifts."""

    direction: int
    send: np.ndarray
    dest: int
    source: int
    start: int
    count: int
    shifted: bool
    position_shift: np.ndarray
    velocity_shift: np.ndarray
    local: bool
    tag: int
    sheared: bool = False


class Halo:
    """Ghost layer of width w around this rank's subdomain, with reusable send lists."""

    def __init__(self, decomp, x_owned, width=None):
        # x_owned should be migrated first: only particles inside this subdomain get complete neighbourhoods.
        w = decomp.ghost_width if width is None else float(width)
        if not 0 < w <= decomp.ghost_width:
            raise DecompositionError(f"halo width {w:g} must be positive and at most ghost_width "
                                     f"{decomp.ghost_width:g} (subdomains are only guaranteed that wide)")
        x = np.array(x_owned, dtype=np.float64, order="C", copy=True)
        if x.ndim != 2 or x.shape[1] != 3:
            raise DecompositionError(f"owned positions must be (N, 3), got {x.shape}")
        self.decomp = decomp
        self.comm = decomp.comm
        self.width = w
        self.n_owned = x.shape[0]
        self.stages = []
        parts = [x]
        n = self.n_owned
        for d in decomp.stage_order():
            low, high = self.comm.Shift(d, 1)
            if low == MPI.PROC_NULL and high == MPI.PROC_NULL:
                continue  # one rank along a wall-bounded direction: nothing to exchange
            ext = parts[0] if len(parts) == 1 else np.concatenate(parts)
            parts = [ext]
            col = ext[:, d]
            empty = np.empty(0, dtype=np.intp)
            to_low = np.flatnonzero(col < decomp.sub_lo[d] + w) if low != MPI.PROC_NULL else empty
            to_high = np.flatnonzero(col >= decomp.sub_hi[d] - w) if high != MPI.PROC_NULL else empty
            at_low_edge = decomp.periodic[d] and decomp.coords[d] == 0
            at_high_edge = decomp.periodic[d] and decomp.coords[d] == decomp.dims[d] - 1
            # To the low neighbour (receiving from the high one), then to the high one (from the low one).
            for send, dest, source, sign, crosses in ((to_low, low, high, +1, at_low_edge),
                                                      (to_high, high, low, -1, at_high_edge)):
                pos_shift, vel_shift = decomp.image_shift(d, sign)
                stage = _Stage(d, send, dest, source, n, 0, bool(crosses), pos_shift, vel_shift,
                               local=decomp.dims[d] == 1, tag=_TAG + 2 * len(self.stages),
                               sheared=bool(crosses) and decomp.shear is not None
                               and d == decomp.shear.gradient)
                ghosts = self._first_exchange(stage, ext)
                stage.count = ghosts.shape[0]
                self.stages.append(stage)
                parts.append(ghosts)
                n += stage.count
        self.x = parts[0] if len(parts) == 1 else np.concatenate(parts)
        self.n_total = n
        self.n_ghost = n - self.n_owned

    def _first_exchange(self, stage, ext):
        """Send the selected positions (shifted across the periodic boundary) and receive the peer's."""
        rows = ext[stage.send]
        if stage.shifted:
            self._shifted(rows, "position", stage)
        if stage.local:
            return rows
        count = np.zeros(1, dtype=np.int64)
        stats = self.decomp.stats
        with stats.halo(8, self.comm):
            self.comm.Sendrecv(np.array([rows.shape[0]], dtype=np.int64), stage.dest, stage.tag,
                               count, stage.source, stage.tag)
        recv = np.empty((int(count[0]), 3), dtype=np.float64)
        with stats.halo(rows.nbytes, self.comm):
            self.comm.Sendrecv(rows, stage.dest, stage.tag + 1, recv, stage.source, stage.tag + 1)
        return recv

    # --- owner -> ghost refresh -----------------------------------------------------------------------------

    def get(self, arr, kind="scalar"):
        """Owned rows of ``arr`` followed by its ghost rows, replaying the recorded stages (no search).

        kind="position" adds the stage position shifts, "velocity" the velocity shifts, "scalar" nothing.
        """
        return self.get_many([arr], [kind])[0]

    def get_many(self, arrays, kinds=None):
        """Extend several owned arrays at once, packing all of them into one message per stage."""
        kinds = ["scalar"] * len(arrays) if kinds is None else list(kinds)
        if len(kinds) != len(arrays):
            raise DecompositionError(f"{len(arrays)} arrays but {len(kinds)} kinds")
        outs = [self._extended(a, k) for a, k in zip(arrays, kinds, strict=True)]
        if not outs:
            return []
        rb = sum(row_bytes(o) for o in outs)
        for st in self.stages:
            stop = st.start + st.count
            if st.local:  # periodic self-images: copy the rows directly, no packing
                for o, k in zip(outs, kinds, strict=True):
                    np.take(o, st.send, axis=0, out=o[st.start:stop], mode="clip")  # indices are valid
                    if st.shifted:
                        self._shifted(o[st.start:stop], k, st)
                continue
            if not (st.shifted and any(k != "scalar" for k in kinds)):
                packed = pack_rows(outs, st.send, rb)
            else:
                shifted = [self._shifted(o[st.send], k, st) for o, k in zip(outs, kinds, strict=True)]
                packed = pack_rows(shifted, None, rb)
            if len(outs) == 1:
                with self.decomp.stats.halo(packed.nbytes, self.comm):
                    self.comm.Sendrecv([packed, MPI.BYTE], st.dest, st.tag + 1,
                                       [byte_rows(outs[0])[st.start:stop], MPI.BYTE], st.source, st.tag + 1)
            else:
                recv = np.empty((st.count, rb), dtype=np.uint8)
                with self.decomp.stats.halo(packed.nbytes, self.comm):
                    self.comm.Sendrecv([packed, MPI.BYTE], st.dest, st.tag + 1,
                                       [recv, MPI.BYTE], st.source, st.tag + 1)
                unpack_rows(recv, outs, st.start)
        return outs

    def _extended(self, arr, kind):
        """A new (n_total, ...) array whose first n_owned rows are ``arr``."""
        if kind not in KINDS:
            raise DecompositionError(f"kind must be one of {KINDS}, got {kind!r}")
        a = np.asarray(arr)
        if a.ndim == 0 or a.shape[0] != self.n_owned:
            raise DecompositionError(f"array has shape {a.shape}, expected {self.n_owned} owned rows")
        if kind != "scalar" and a.shape[1:] != (3,):
            raise DecompositionError(f"kind={kind!r} needs an (N, 3) array, got {a.shape}")
        out = np.empty((self.n_total,) + a.shape[1:], dtype=a.dtype)
        out[:self.n_owned] = a
        return out

    def _shifted(self, rows, kind, stage):
        """Rows with the stage's image shift added for vector kinds (rows is already a fresh copy); sheared
        image positions get their flow coordinate wrapped (`Decomposition.wrap_flow`)."""
        if kind == "position":
            rows += stage.position_shift
            if stage.sheared:
                self.decomp.wrap_flow(rows)
        elif kind == "velocity":
            rows += stage.velocity_shift
        return rows

    # --- ghost -> owner accumulation ------------------------------------------------------------------------

    def reverse(self):
        """This halo without its positions: enough to `put` sums home, without holding the ghost rows."""
        r = shallow_copy(self)
        r.x = None
        return r

    def put_with(self, take, add):
        """`put` over storage the caller keeps: ``take(start, count)`` returns the (count, ...) shares of the
        ghost rows [start, start + count) (and may clear them), ``add(rows, values)`` adds values onto those
        rows (owned or ghost). Stage by stage in reverse, as `put`; no (n_total, ...) array is made."""
        for st in reversed(self.stages):
            ghosts = np.ascontiguousarray(take(st.start, st.count))
            if st.local:
                back = ghosts
            else:
                back = np.empty((st.send.shape[0],) + ghosts.shape[1:], dtype=ghosts.dtype)
                with self.decomp.stats.halo(ghosts.nbytes, self.comm):
                    self.comm.Sendrecv([byte_rows(ghosts), MPI.BYTE], st.source, st.tag + 1,
                                       [byte_rows(back), MPI.BYTE], st.dest, st.tag + 1)
            add(st.send, back)

    def put(self, arr_ext, copy=True):
        """Sum each ghost row back onto the row it copies, stage by stage in reverse; returns n_owned rows.

        copy=False sums in place into ``arr_ext`` (C-contiguous) and returns a view of its owned rows.
        """
        acc = np.array(arr_ext, order="C", copy=True) if copy else np.ascontiguousarray(arr_ext)
        if acc.ndim == 0 or acc.shape[0] != self.n_total:
            raise DecompositionError(f"array has shape {acc.shape}, expected {self.n_total} rows")

        def add(rows, values):
            acc[rows] += values  # send lists of one stage hold distinct rows, so += equals np.add.at

        self.put_with(lambda start, count: acc[start:start + count], add)
        return acc[:self.n_owned].copy() if copy else acc[:self.n_owned]
