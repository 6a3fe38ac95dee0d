"""Particle migration: send every row of a set of field arrays to the rank that owns its position."""

import numpy as np
from mpi4py import MPI

from ._buffers import pack_rows, row_bytes, unpack_rows
from .layout import DecompositionError


def _check_fields(fields, position_key):
    """The non-None fields as C-contiguous arrays, all with the first dimension of the positions."""
    if fields.get(position_key) is None:
        raise DecompositionError(f"fields has no position array {position_key!r}")
    n = np.shape(fields[position_key])[0]
    arrays = {}
    for key, value in fields.items():
        if value is None:
            continue
        a = np.ascontiguousarray(value)
        if a.ndim == 0 or a.shape[0] != n:
            raise DecompositionError(
                f"field {key!r} has shape {a.shape}, expected {n} rows like {position_key!r}")
        arrays[key] = a
    return n, arrays


def migrate(decomp, fields, position_key="x", copy=True, velocity_key=None):
    """Wrap positions and move each row of every field to its owner rank; returns a new dict of arrays.

    Rows kept on this rank come first in their original order, then received rows ordered by source rank.
    One Alltoall of counts and one Alltoallv of a packed byte buffer. With ``copy`` (the default) the input
    arrays are not modified and none is returned; with copy=False a caller that drops its inputs lets the
    positions wrap in place and gets its own arrays back wherever no row left or arrived (most steps).
    With a Lees-Edwards shear, ``velocity_key`` names the velocity field that takes the jump of a row
    crossing the shear boundary (`Decomposition.wrap`; wrapped in place when copy=False).
    Every rank must pass the same keys with the same dtypes and trailing shapes (packed in sorted key order).
    """
    n, arrays = _check_fields(fields, position_key)
    x = arrays[position_key]
    if copy or x.dtype != np.float64:
        x = np.array(x, dtype=np.float64, copy=True)
    v = None
    if decomp.shear is not None and velocity_key is not None:
        v = arrays[velocity_key]
        if copy or v.dtype != np.float64:
            v = np.array(v, dtype=np.float64, copy=True)
        arrays[velocity_key] = v
    x = decomp.wrap(x, v)
    arrays[position_key] = x
    keys = sorted(arrays)
    values = [arrays[k] for k in keys]

    if decomp.size == 1:
        moved = [a.copy() if copy and a is not x and a is not v else a for a in values]
    else:
        moved = _exchange(decomp, decomp.owner(x), values, copy)

    out = dict(zip(keys, moved, strict=True))
    return {k: (None if v is None else out[k]) for k, v in fields.items()}


def exchange_rows(decomp, fields, dest):
    """Send row i of every field to rank ``dest[i]``; returns a new dict of arrays (no position needed).

    The general form of `migrate` for a caller that chooses the destinations itself (e.g. output rows
    redistributed in blocks of global id). Rows kept come first in their order, then received rows by source.
    """
    keys = sorted(k for k, v in fields.items() if v is not None)
    values = [np.ascontiguousarray(fields[k]) for k in keys]
    dest = np.asarray(dest, dtype=np.int64)
    n = dest.shape[0]
    for k, a in zip(keys, values, strict=True):
        if a.ndim == 0 or a.shape[0] != n:
            raise DecompositionError(f"field {k!r} has shape {a.shape}, expected {n} rows like dest")
    if n and (dest.min() < 0 or dest.max() >= decomp.size):
        raise DecompositionError(f"dest holds ranks outside [0, {decomp.size})")
    if decomp.size == 1:
        moved = [a.copy() for a in values]
    else:
        moved = _exchange(decomp, dest, values, True)
    return dict(zip(keys, moved, strict=True))


def _exchange(decomp, dest, values, copy):
    """Alltoall the per-destination row counts, then Alltoallv all leaving rows packed in one byte matrix;
    without ``copy``, the arrays themselves come back where no row left or arrived."""
    comm, rank, size = decomp.comm, decomp.rank, decomp.size
    keep = np.flatnonzero(dest == rank)
    leave = np.flatnonzero(dest != rank)
    leave = leave[np.argsort(dest[leave], kind="stable")]
    send_counts = np.bincount(dest[leave], minlength=size).astype(np.int64)
    recv_counts = np.empty(size, dtype=np.int64)
    st = decomp.stats
    with st.collective(send_counts.nbytes, comm):
        comm.Alltoall(send_counts, recv_counts)
    # Every rank calls the Alltoallv, also one that neither sends nor receives: skipping it there (a local
    # "nothing moves" shortcut) deadlocks as soon as two other ranks do exchange rows (3+ ranks).
    rb = sum(row_bytes(a) for a in values)
    send = pack_rows(values, leave, rb)
    recv = np.empty((int(recv_counts.sum()), rb), dtype=np.uint8)
    s_bytes, r_bytes = send_counts * rb, recv_counts * rb
    s_displ = np.concatenate(([0], np.cumsum(s_bytes)[:-1]))
    r_displ = np.concatenate(([0], np.cumsum(r_bytes)[:-1]))
    with st.collective(send.nbytes, comm):
        comm.Alltoallv([send, s_bytes, s_displ, MPI.BYTE], [recv, r_bytes, r_displ, MPI.BYTE])
    st.migrations += 1
    st.migration_rows += int(leave.shape[0])
    st.migration_bytes += int(send.nbytes)
    st.migration_peers += int(np.count_nonzero(send_counts))

    n_keep = keep.shape[0]
    if not copy and n_keep == dest.shape[0] and recv.shape[0] == 0:
        return list(values)
    moved = []
    for a in values:
        b = np.empty((n_keep + recv.shape[0],) + a.shape[1:], dtype=a.dtype)
        b[:n_keep] = a[keep]
        moved.append(b)
    unpack_rows(recv, moved, n_keep)
    return moved
