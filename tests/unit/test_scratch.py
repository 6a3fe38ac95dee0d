"""Reused work arrays: the requested shape, C-contiguous, the same memory while it fits."""

import numpy as np

from sphve.core.scratch import Scratch


def test_scratch_reuses_and_grows():
    s = Scratch()
    a = s.array("sums", (2, 3, 100))
    assert a.shape == (2, 3, 100) and a.flags.c_contiguous
    b = s.array("sums", (2, 3, 110))  # within the 20% headroom: same buffer
    assert np.shares_memory(a, b)
    c = s.array("sums", (2, 3, 1000))  # larger: a new buffer
    assert c.shape == (2, 3, 1000) and not np.shares_memory(a, c)
    assert s.array("ids", 5, np.int64).dtype == np.int64
    s.clear()
    assert not np.shares_memory(c, s.array("sums", (2, 3, 1000)))
