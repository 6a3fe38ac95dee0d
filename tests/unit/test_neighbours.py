"""The z-column cell list: every unordered pair within r_cut visited exactly once, ranges trimmed.

Reference: a direct O(N^2) count of the pairs closer than r_cut among random points (no periodic
images: the grid covers the points, as it covers a rank's owned + ghost particles).
"""

import numpy as np
import pytest

from sphve.core.neighbours import CellGrid, CellTable, count_pairs
from sphve.physics.rates import BUF, check_buffer


def _direct(x, r_cut, n_owned):
    d = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=2)
    iu = np.triu_indices(len(x), 1)
    close = d[iu] < r_cut
    some_owned = (iu[0] < n_owned) | (iu[1] < n_owned)
    return int(np.sum(close & some_owned))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_columns_visit_each_pair_once(seed):
    rng = np.random.default_rng(seed)
    x = rng.random((1500, 3)) * [1.0, 0.8, 1.3]
    r_cut = 0.17
    grid = CellGrid.covering(np.zeros(3), np.array([1.0, 0.8, 1.3]), r_cut)
    cols = grid.columns(x, len(x))
    assert count_pairs(cols.table, cols.pos, r_cut) == _direct(x, r_cut, len(x))


def test_columns_with_ghosts_cover_every_owned_pair():
    """Owned particles inside, 'ghosts' in a shell: all pairs with an owned particle are visited (a few
    ghost-ghost pairs of mixed home cells may be visited too, never an owned pair twice)."""
    rng = np.random.default_rng(5)
    x = rng.random((2000, 3)) * 1.4 - 0.2
    inside = np.all((x >= 0.0) & (x < 1.0), axis=1)
    x = np.concatenate([x[inside], x[~inside]])
    n_owned = int(inside.sum())
    r_cut = 0.2
    grid = CellGrid.covering(np.full(3, -0.2), np.full(3, 1.2), r_cut)
    cols = grid.columns(x, n_owned)
    visited = count_pairs(cols.table, cols.pos, r_cut)
    needed = _direct(x, r_cut, n_owned)
    ghost_pairs = _direct(x[n_owned:], r_cut, len(x) - n_owned)
    assert needed <= visited <= needed + ghost_pairs


def test_unsort_restores_row_order():
    rng = np.random.default_rng(3)
    x = rng.random((300, 3))
    grid = CellGrid.covering(np.zeros(3), np.ones(3), 0.3)
    cols = grid.columns(x, 200)
    np.testing.assert_array_equal(cols.unsort(cols.xs), x[:200, 0])


def test_buffer_overflow_is_an_error():
    """A column of 5 cells with more particles than the scatter buffer is refused, a full one is not."""
    ncell = np.array([1, 1, 7])
    counts = np.array([0, 0, 200, BUF - 400, 200, 0, 0])
    start = np.concatenate([[0], np.cumsum(counts)])
    table = CellTable(start, None, None, None, ncell, 2, False, np.zeros(0, np.bool_))
    check_buffer(table)
    counts[5] = 1
    table = CellTable(np.concatenate([[0], np.cumsum(counts)]), None, None, None, ncell, 2, False,
                      np.zeros(0, np.bool_))
    with pytest.raises(RuntimeError, match=f"holds {BUF + 1} particles, more than the pair buffer"):
        check_buffer(table)


def test_grid_around_a_subdomain_has_faces_on_its_faces():
    """Cell faces on the subdomain faces (owned and ghost particles never share a cell), cells at least
    r_cut/2 wide, and the grid reaching r_cut beyond the subdomain on every side."""
    r_cut = 0.04
    lo, hi = np.array([0.25, 0.0, 0.1]), np.array([0.5, 1.0, 0.113])  # the last is a sliver
    g = CellGrid.around(lo, hi, r_cut)
    assert np.all(g.size >= r_cut / 2 - 1e-15)
    assert np.all(g.lo <= lo - r_cut + 1e-12)
    assert np.all(g.lo + g.ncell * g.size >= hi + r_cut - 1e-12)
    faces = (lo[:2] - g.lo[:2]) / g.size[:2], (hi[:2] - g.lo[:2]) / g.size[:2]
    for f in faces:
        np.testing.assert_allclose(f, np.round(f), atol=1e-9)
