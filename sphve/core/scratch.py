"""Work arrays reused from step to step, so the pair passes write to memory that is already mapped.

A fresh 10-30 MB accumulator per pass costs a page fault per 4 KB on first touch, taken while the
threads work (and contended between them); keeping the buffers removes that. Contents are undefined:
the kernels zero what they accumulate into, each thread its own part.
"""

import numpy as np


class Scratch:
    """Named, growable buffers handed out as C-contiguous arrays of a requested shape."""

    def __init__(self):
        self._buf = {}

    def array(self, name, shape, dtype=np.float64):
        """An array of ``shape`` backed by buffer ``name`` (grown by 20% headroom when too small)."""
        size = int(np.prod(shape))
        buf = self._buf.get(name)
        if buf is None or buf.size < size or buf.dtype != np.dtype(dtype):
            buf = np.empty(int(size * 1.2) + 64, dtype)
            self._buf[name] = buf
        return buf[:size].reshape(shape)

    def clear(self):
        """Drop every buffer (the bench does this to trace one step's allocations in full)."""
        self._buf.clear()
