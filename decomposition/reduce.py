"""Fused, buffer-based reductions and output gathers over an explicit communicator (no pickling)."""

import numpy as np
from mpi4py import MPI

from ._buffers import byte_rows, row_bytes


def allreduce_sum(comm, buf):
    """Element-wise sum over ranks of a numpy array of any shape, in one Allreduce; returns a new array."""
    a = np.ascontiguousarray(buf)
    out = np.empty_like(a)
    comm.Allreduce(a, out, op=MPI.SUM)
    return out


def allreduce_scalar(comm, value, op, dtype=np.float64):
    """Reduce one scalar over ranks with ``op`` through 1-element buffers; returns a numpy scalar."""
    send = np.array([value], dtype=dtype)
    recv = np.empty_like(send)
    comm.Allreduce(send, recv, op=op)
    return recv[0]


def allreduce_max(comm, buf):
    """Element-wise maximum over ranks of a float array, in one Allreduce; returns a new array."""
    a = np.ascontiguousarray(buf, dtype=np.float64)
    out = np.empty_like(a)
    comm.Allreduce(a, out, op=MPI.MAX)
    return out


def allgather_rows(comm, row):
    """Every rank's float row (same length on all), stacked in rank order on every rank: one Allgather."""
    a = np.ascontiguousarray(row, dtype=np.float64)
    out = np.empty((comm.Get_size(),) + a.shape, dtype=np.float64)
    comm.Allgather(a, out)
    return out


def ranks_on_node(comm):
    """How many ranks of ``comm`` share this rank's node (its shared-memory group)."""
    node = comm.Split_type(MPI.COMM_TYPE_SHARED)
    try:
        return node.Get_size()
    finally:
        node.Free()


def first_message(comm, message):
    """The message (a str or None) of the lowest rank that has one, on every rank; None if none has.

    Collective, so ranks agree on an error before any leaves (none is left waiting for a failed one); off
    the hot path, so the strings travel pickled.
    """
    return next((m for m in comm.allgather(message) if m is not None), None)


def offsets(comm, n_local):
    """Global offset of this rank's first row and the global row count, from an Exscan and an Allreduce."""
    send = np.array([n_local], dtype=np.int64)
    offset = np.zeros(1, dtype=np.int64)
    total = np.empty(1, dtype=np.int64)
    comm.Exscan(send, offset, op=MPI.SUM)
    if comm.Get_rank() == 0:
        offset[0] = 0  # Exscan leaves rank 0's receive buffer undefined
    comm.Allreduce(send, total, op=MPI.SUM)
    return int(offset[0]), int(total[0])


def gather_rows(comm, arr, root=0):
    """Gatherv the rows of an (n_local, ...) array to ``root``, in rank order; None elsewhere.

    Any dtype travels as bytes, so every rank must pass the same dtype and trailing shape.
    """
    a = np.ascontiguousarray(arr)
    rb = row_bytes(a)
    counts = np.zeros(comm.Get_size(), dtype=np.int64) if comm.Get_rank() == root else None
    comm.Gather(np.array([a.shape[0]], dtype=np.int64), counts, root=root)
    send = [byte_rows(a), MPI.BYTE]
    if comm.Get_rank() != root:
        comm.Gatherv(send, None, root=root)
        return None
    out = np.empty((int(counts.sum()),) + a.shape[1:], dtype=a.dtype)
    nbytes = counts * rb
    displs = np.concatenate(([0], np.cumsum(nbytes)[:-1]))
    comm.Gatherv(send, [byte_rows(out), nbytes, displs, MPI.BYTE], root=root)
    return out
