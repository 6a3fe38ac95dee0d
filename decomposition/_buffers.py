"""Byte views of row-major arrays, so that rows of any dtype travel in one MPI.BYTE message, unpickled."""

import numpy as np


def row_bytes(a):
    """Number of bytes in one row (first-axis slice) of array ``a``."""
    return a.dtype.itemsize * int(np.prod(a.shape[1:], dtype=np.int64))


def byte_rows(a):
    """View a C-contiguous array as an (n_rows, row_bytes) uint8 matrix; works for zero rows."""
    if not a.flags.c_contiguous:
        raise ValueError("byte_rows needs a C-contiguous array")
    return a.reshape(-1).view(np.uint8).reshape(a.shape[0], row_bytes(a))


def pack_rows(arrays, index=None, nbytes=None):
    """Rows ``index`` (all if None) of several arrays in one contiguous uint8 matrix, fields side by side."""
    widths = [row_bytes(a) for a in arrays]
    n = arrays[0].shape[0] if index is None else len(index)
    out = np.empty((n, sum(widths) if nbytes is None else nbytes), dtype=np.uint8)
    col = 0
    for a, w in zip(arrays, widths, strict=True):
        rows = byte_rows(np.ascontiguousarray(a))
        out[:, col:col + w] = rows if index is None else rows[index]
        col += w
    return out


def unpack_rows(packed, outs, start):
    """Scatter a packed uint8 matrix (made by pack_rows) into rows ``start:start+len(packed)`` of ``outs``."""
    col = 0
    stop = start + packed.shape[0]
    for out in outs:
        w = row_bytes(out)
        byte_rows(out)[start:stop] = packed[:, col:col + w]
        col += w
