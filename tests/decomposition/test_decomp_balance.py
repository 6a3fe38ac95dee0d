"""Load balance: quantile edges of a known load, the ghost-width spacing, and balanced edges over ranks."""

import numpy as np
import pytest
from mpi4py import MPI

from decomposition import Decomposition, DecompositionError, imbalance, migrate
from decomposition.balance import _spaced, quantile_edges


def test_quantile_edges_of_a_linear_load():
    """Load density rho(x) = x on [0, 1): cumulative x^2/2, so the halves split at 1/sqrt(2) and the
    thirds at sqrt(1/3), sqrt(2/3); 4096 bins of the exact cell loads, linear inside a bin (error < 1e-4)."""
    nb = 4096
    b = np.linspace(0, 1, nb + 1)
    hist = (b[1:] ** 2 - b[:-1] ** 2) / 2
    np.testing.assert_allclose(quantile_edges(hist, 0.0, 1.0, 2), [0, 2 ** -0.5, 1], atol=1e-4)
    np.testing.assert_allclose(quantile_edges(hist, 0.0, 1.0, 3), [0, (1 / 3) ** 0.5, (2 / 3) ** 0.5, 1],
                               atol=1e-4)
    np.testing.assert_allclose(quantile_edges(np.zeros(8), 2.0, 6.0, 4), [2, 3, 4, 5, 6])


def test_spaced_keeps_ghost_width_and_moves_little():
    """Edges bunched at one end are pushed apart to the ghost width; feasible ones are left alone."""
    np.testing.assert_allclose(_spaced([0, 0.1, 0.2, 0.3, 4], 0.0, 4.0, 1.0), [0, 1, 2, 3, 4])
    np.testing.assert_allclose(_spaced([0, 3.9, 3.95, 4], 0.0, 4.0, 1.0), [0, 2, 3, 4])
    np.testing.assert_allclose(_spaced([0, 1.5, 2.7, 4], 0.0, 4.0, 1.0), [0, 1.5, 2.7, 4])


def test_imbalance():
    assert imbalance([2, 1, 1, 0]) == 2.0
    assert imbalance([3, 3]) == 1.0
    assert imbalance([0, 0]) == 1.0


def test_set_edges_rejects_thin_subdomains_and_wrong_counts():
    dec = Decomposition(MPI.COMM_SELF, [0, 0, 0], [4, 1, 1], [True] * 3, ghost_width=1.0, dims=[1, 1, 1])
    with pytest.raises(DecompositionError, match="direction x: 3 edges for 1 ranks"):
        dec.set_edges([[0, 2, 4], [0, 1], [0, 1]])
    dec.set_edges([[0, 4.0000001], [0, 1], [0, 1]])  # outer edges are reset to lo, hi exactly
    assert dec.edges[0].tolist() == [0.0, 4.0]


@pytest.mark.mpi(min_size=2)
def test_balance_evens_out_a_skewed_slab():
    """Rows uniform in x on [0, 8) but with three times as many in [0, 2): the count-balanced edges give
    every rank the same number of rows to one histogram bin (BINS_PER_RANK = 256: a few rows), identical on
    every rank; relax = 0.5 moves each edge half way; no edge comes closer than the ghost width."""
    comm = MPI.COMM_WORLD
    size = comm.Get_size()
    dec = Decomposition(comm, [0, 0, 0], [8, 1, 1], [True, True, True], ghost_width=0.5, dims=[size, 1, 1])
    rng = np.random.default_rng(7 + comm.Get_rank())
    n = 4000
    x = rng.random((n, 3)) * [8, 1, 1]
    x = np.concatenate([x, rng.random((2 * n, 3)) * [2, 1, 1]])  # the dense quarter
    x = migrate(dec, {"x": x})["x"]
    before = imbalance(dec.sum(np.eye(size)[comm.Get_rank()] * len(x)))
    old = dec.edges[0].copy()
    half = Decomposition(comm, [0, 0, 0], [8, 1, 1], [True] * 3, ghost_width=0.5, dims=[size, 1, 1])
    loads = dec.balance(x)
    assert loads.sum() == comm.allreduce(len(x)) and imbalance(loads) == pytest.approx(before)
    x = migrate(dec, {"x": x})["x"]
    counts = dec.sum(np.eye(size)[comm.Get_rank()] * len(x))
    assert imbalance(counts) < 1.01 < before
    assert np.all(np.diff(dec.edges[0]) >= 0.5 * (1 - 1e-12))
    every = comm.allgather(dec.edges[0].tobytes())
    assert all(e == every[0] for e in every)
    half.balance(x, relax=0.5)  # from the even split, half way to the same target
    np.testing.assert_allclose(half.edges[0], old + 0.5 * (dec.edges[0] - old), atol=1e-12)


@pytest.mark.mpi(min_size=2)
def test_comm_stats_count_what_was_sent():
    """A refresh of one float64 column sends 8 bytes per row of every non-local stage, one message each;
    a migration counts the rows that left (those outside this rank's subdomain) and their bytes."""
    from decomposition import Halo

    comm = MPI.COMM_WORLD
    dec = Decomposition(comm, [0, 0, 0], [8, 1, 1], [True] * 3, ghost_width=0.5, dims=[comm.Get_size(), 1, 1])
    rng = np.random.default_rng(11 + comm.Get_rank())
    x = rng.random((500, 3)) * [8, 1, 1]
    leaving = int(np.count_nonzero(dec.owner(x) != dec.rank))
    dec.stats.reset()
    x = migrate(dec, {"x": x})["x"]
    assert dec.stats.migrations == 1 and dec.stats.migration_rows == leaving
    assert dec.stats.migration_bytes == 24 * leaving
    halo = Halo(dec, x)
    dec.stats.reset()
    halo.get(np.ones(len(x)))
    remote = [st for st in halo.stages if not st.local]
    assert dec.stats.halo_messages == len(remote)
    assert dec.stats.halo_bytes == 8 * sum(len(st.send) for st in remote)
    assert dec.stats.halo_seconds > 0 and dec.stats.halo_wait_seconds == 0  # no probe: no barrier
    dec.stats.probe = True
    dec.stats.reset()
    assert dec.stats.probe  # reset keeps the mode
    dec.sum(np.ones(3))
    assert dec.stats.collectives == 1 and dec.stats.collective_wait_seconds > 0
    assert "probe" not in dec.stats.as_dict()
