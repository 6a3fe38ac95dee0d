"""Reductions and output gathers against closed-form sums over rank numbers."""

import numpy as np
import pytest
from mpi4py import MPI

from decomposition import Decomposition

T = True


def make(comm):
    return Decomposition(comm, [0, 0, 0], [1, 1, 1], [T, T, T], 0.01, layout="slab")


def check_reductions(comm):
    d = make(comm)
    r, p = d.rank, d.size
    buf = np.arange(6.0).reshape(2, 3) * (r + 1)
    before = buf.copy()
    out = d.sum(buf)
    np.testing.assert_array_equal(buf, before)                     # input untouched
    np.testing.assert_allclose(out, np.arange(6.0).reshape(2, 3) * p * (p + 1) / 2, rtol=1e-14)
    ints = d.sum(np.array([r, 1], dtype=np.int64))
    assert ints.dtype == np.int64 and ints.tolist() == [p * (p - 1) // 2, p]
    assert d.min(r + 0.5) == 0.5 and d.max(np.float64(r + 0.5)) == p - 0.5
    assert d.sum_int(r) == p * (p - 1) // 2 and isinstance(d.sum_int(r), int)
    # Rank r holds r rows, so rank 0 contributes none.
    offset, total = d.offsets(r)
    assert (offset, total) == (r * (r - 1) // 2, p * (p - 1) // 2)
    rows = np.full((r, 3), float(r))
    flags = np.full(r, r % 2 == 1)
    small = np.full(r, r, dtype=np.int8)
    root = p - 1
    got = [d.gather_rows(a, root=root) for a in (rows, flags, small)]
    expect_rank = np.repeat(np.arange(p), np.arange(p))
    if r == root:
        np.testing.assert_array_equal(got[0], np.repeat(expect_rank[:, None], 3, axis=1).astype(float))
        np.testing.assert_array_equal(got[1], expect_rank % 2 == 1)
        assert got[2].dtype == np.int8 and got[2].tolist() == expect_rank.tolist()
    else:
        assert got == [None, None, None]


def test_reductions_serial():
    check_reductions(MPI.COMM_SELF)


@pytest.mark.mpi(min_size=1)
def test_reductions_mpi(comm):
    check_reductions(comm)
