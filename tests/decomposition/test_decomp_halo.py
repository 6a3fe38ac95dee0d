"""Ghost layers against brute force on the gathered global particle set: pairs, ghost images, get and put."""

import itertools

import numpy as np
import pytest
from mpi4py import MPI

from decomposition import Decomposition, DecompositionError, Halo

T, F = True, False
W = 0.2  # ghost width = cut-off radius of the pair searches

# name -> (box lengths as a function of the communicator size, periodic, Decomposition keywords, n particles)
CASES = {
    "periodic-slab": (lambda p: (1.0, 1.0, 1.0), (T, T, T), dict(layout="slab"), 400),
    "periodic-box": (lambda p: (1.0, 1.0, 1.0), (T, T, T), dict(layout="box"), 400),
    "periodic-dims-y": (lambda p: (1.0, 1.0, 1.0), (T, T, T), dict(dims=(1, 0, 1)), 400),
    "zwall-slab": (lambda p: (1.0, 1.0, 1.0), (T, T, F), dict(layout="slab"), 400),
    "zwall-box": (lambda p: (1.0, 1.0, 1.0), (T, T, F), dict(layout="box"), 400),
    "zwall-dims-z": (lambda p: (1.0, 1.0, 1.0), (T, T, F), dict(dims=(1, 1, 0)), 400),
    # Subdomain x width 0.3 and periodic z length 0.3 lie in [w, 2w): one neighbour seen through two images.
    "thin-periodic": (lambda p: (0.3 * p, 1.0, 0.3), (T, T, T), dict(dims=(0, 1, 1)), 120),
    "thin-xwall": (lambda p: (0.3 * p, 1.0, 0.3), (F, T, T), dict(dims=(0, 1, 1)), 120),
}


def build(comm, case, seed=1, width=None, ghost_width=W):
    """Same global particles on every rank; each rank keeps those it owns and builds its halo."""
    lengths, periodic, kwargs, n = CASES[case]
    n = n * (comm.Get_size() if case.startswith("thin") else 1)
    hi = np.array(lengths(comm.Get_size()))
    dec = Decomposition(comm, [0.0, 0.0, 0.0], hi, periodic, ghost_width, **kwargs)
    xg = np.random.default_rng(seed).random((n, 3)) * hi
    gid = np.flatnonzero(dec.owner(xg) == dec.rank)
    halo = Halo(dec, xg[gid], width=width)
    gid_ext = halo.get(gid)
    return dec, xg, gid, halo, gid_ext


def image_of(dec, xg, gid_ext, x_ext):
    """Integer image vector of each extended row; its position must be exactly x_gid + s L."""
    s = np.rint((x_ext - xg[gid_ext]) / dec.length).astype(np.int64)
    np.testing.assert_array_equal(x_ext, xg[gid_ext] + s * dec.length)
    assert np.all(s[:, ~np.array(dec.periodic)] == 0)
    return s


def pairs_within(xa, xb, rc):
    """Index pairs (i, j) with |xa_i - xb_j| < rc; the same float formula for brute force and halo."""
    d2 = ((xa[:, None, :] - xb[None, :, :]) ** 2).sum(axis=-1)
    return np.nonzero(d2 < rc * rc)


def sorted_rows(a):
    """Rows in lexicographic order, so that two multisets of rows compare with array_equal."""
    a = np.asarray(a, dtype=np.int64)
    return a[np.lexsort(a.T[::-1])]


def brute_force_pairs(dec, xg, owned, rc):
    """(gid_i, gid_j, s) for owned i and every image x_j + s L of the global set, minimum-image free."""
    rows = []
    for s in itertools.product(*[(-1, 0, 1) if p else (0,) for p in dec.periodic]):
        i, j = pairs_within(xg[owned], xg + np.array(s) * dec.length, rc)
        keep = ~((owned[i] == j) & (np.array(s) == 0).all())
        rows.append(np.column_stack([owned[i][keep], j[keep], np.tile(s, (int(keep.sum()), 1))]))
    return sorted_rows(np.concatenate(rows))


def halo_pairs(dec, xg, halo, gid_ext, rc):
    """(gid_i, gid_j, s) from a brute-force search of owned rows against the local extended set."""
    s = image_of(dec, xg, gid_ext, halo.x)
    i, j = pairs_within(halo.x[:halo.n_owned], halo.x, rc)
    keep = i != j
    i, j = i[keep], j[keep]
    return sorted_rows(np.column_stack([gid_ext[i], gid_ext[j], s[j]]))


def extended_region(dec, coords, w):
    """[lo, hi) of the owned box of the rank at ``coords`` grown by w, except across walls."""
    p = np.array(dec.dims)
    c = np.array(coords)
    sub_lo = dec.lo + dec.length * c / p
    sub_hi = np.where(c == p - 1, dec.hi, dec.lo + dec.length * (c + 1) / p)
    per = np.array(dec.periodic)
    return (sub_lo - np.where(per | (c > 0), w, 0.0), sub_hi + np.where(per | (c < p - 1), w, 0.0),
            sub_lo, sub_hi)


def expected_ghosts(dec, xg, coords, w):
    """(gid, s) of every image x + s L inside the grown box of ``coords`` that is not the owned copy."""
    e_lo, e_hi, sub_lo, sub_hi = extended_region(dec, coords, w)
    rows = []
    for s in itertools.product(*[(-1, 0, 1) if p else (0,) for p in dec.periodic]):
        y = xg + np.array(s) * dec.length
        inside = np.all((y >= e_lo) & (y < e_hi), axis=1)
        if not any(s):
            inside &= ~np.all((y >= sub_lo) & (y < sub_hi), axis=1)
        g = np.flatnonzero(inside)
        rows.append(np.column_stack([g, np.tile(s, (len(g), 1))]))
    return sorted_rows(np.concatenate(rows))


def all_ok(comm, ok):
    """True on every rank only if ok holds on every rank (so that all ranks assert the same)."""
    flag = np.array([1 if ok else 0], dtype=np.int64)
    comm.Allreduce(MPI.IN_PLACE, flag, op=MPI.MIN)
    return bool(flag[0])


# --- checks shared by the serial (COMM_SELF) and the MPI (COMM_WORLD) tests ---------------------------------

def check_pairs_and_ghosts(comm, case, width=None, ghost_width=W):
    dec, xg, gid, halo, gid_ext = build(comm, case, width=width, ghost_width=ghost_width)
    w = halo.width
    assert dec.sum_int(halo.n_owned) == len(xg)                 # every particle owned exactly once
    assert halo.n_total == halo.n_owned + halo.n_ghost == len(halo.x) == len(gid_ext)
    np.testing.assert_array_equal(halo.x[:halo.n_owned], xg[gid])
    got = halo_pairs(dec, xg, halo, gid_ext, w)
    ref = brute_force_pairs(dec, xg, gid, w)
    s = image_of(dec, xg, gid_ext, halo.x)
    ghosts = sorted_rows(np.column_stack([gid_ext, s])[halo.n_owned:])
    ref_ghosts = expected_ghosts(dec, xg, dec.coords, w)
    assert all_ok(comm, np.array_equal(got, ref))            # same multiset: nothing missing, nothing twice
    assert all_ok(comm, np.array_equal(ghosts, ref_ghosts))  # ghosts are exactly the images in the layer
    assert all_ok(comm, len(np.unique(ghosts, axis=0)) == len(ghosts))
    return dec, halo


def check_get(comm, case):
    """Reference: the global fields indexed by each ghost's gid (itself checked against halo.x)."""
    dec, xg, gid, halo, gid_ext = build(comm, case)
    image_of(dec, xg, gid_ext, halo.x)
    rng = np.random.default_rng(5)
    n = len(xg)
    f, v, tau = rng.random(n), rng.random((n, 3)), rng.random((n, 6))
    flag, mask = (np.arange(n) % 5).astype(np.int8), np.arange(n) % 3 == 0
    ok = np.array_equal(halo.get(f[gid]), f[gid_ext])
    ok &= np.array_equal(halo.get(xg[gid], kind="position"), halo.x)
    ok &= np.array_equal(halo.get(v[gid], kind="velocity"), v[gid_ext])
    ok &= np.array_equal(halo.get(flag[gid]), flag[gid_ext])
    outs = halo.get_many([f[gid], xg[gid], v[gid], tau[gid], flag[gid], mask[gid]],
                         ["scalar", "position", "velocity", "scalar", "scalar", "scalar"])
    refs = [f[gid_ext], halo.x, v[gid_ext], tau[gid_ext], flag[gid_ext], mask[gid_ext]]
    for out, ref in zip(outs, refs, strict=True):
        ok &= out.dtype == ref.dtype and np.array_equal(out, ref)
    ok &= halo.get_many([]) == []
    assert all_ok(comm, ok)


def check_put(comm, case):
    """Reference: 1 + the number of images of each particle in every rank's grown box (brute force)."""
    dec, xg, gid, halo, gid_ext = build(comm, case)
    copies = np.zeros(len(xg), dtype=np.int64)
    for c in np.ndindex(*dec.dims):
        copies += np.bincount(expected_ghosts(dec, xg, c, halo.width)[:, 0], minlength=len(xg))
    ones = halo.put(np.ones(halo.n_total))
    ok = np.array_equal(ones, 1.0 + copies[gid])
    v = np.random.default_rng(2).random((len(xg), 3))
    summed = halo.put(halo.get(v[gid]))
    ok &= bool(np.allclose(summed, v[gid] * (1 + copies[gid])[:, None], rtol=1e-13, atol=0))
    ok &= dec.sum_int(halo.n_ghost) == int(copies.sum())
    # put_with over caller-kept storage: the same sums as put, the ghost rows cleared by take
    store = halo.get(v[gid])

    def take(start, count):
        rows = store[start:start + count].copy()
        store[start:start + count] = 0.0
        return rows

    def add(rows, values):
        np.add.at(store, rows, values)

    halo.put_with(take, add)
    ok &= bool(np.allclose(store[:halo.n_owned], summed, rtol=1e-13, atol=0))
    ok &= not np.any(store[halo.n_owned:])
    assert all_ok(comm, ok)


# --- serial -------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("case", ["periodic-box", "zwall-slab", "thin-periodic"])
def test_get_serial(case):
    check_get(MPI.COMM_SELF, case)


@pytest.mark.parametrize("case", ["periodic-box", "zwall-dims-z", "thin-periodic", "thin-xwall"])
def test_put_serial(case):
    check_put(MPI.COMM_SELF, case)


@pytest.mark.parametrize("case", sorted(CASES))
def test_pairs_serial(case):
    dec, halo = check_pairs_and_ghosts(MPI.COMM_SELF, case)
    assert halo.n_ghost > 0 or not any(dec.periodic)


def test_serial_two_images_of_one_neighbour():
    """Periodic z length 0.3 in [w, 2w): some pairs must appear with two different image vectors."""
    dec, xg, gid, halo, gid_ext = build(MPI.COMM_SELF, "thin-periodic")
    got = halo_pairs(dec, xg, halo, gid_ext, W)
    _, counts = np.unique(got[:, :2], axis=0, return_counts=True)
    assert counts.max() >= 2


def test_width_checks():
    dec = Decomposition(MPI.COMM_SELF, [0, 0, 0], [1, 1, 1], [T, T, T], 0.2)
    x = np.random.default_rng(3).random((50, 3))
    with pytest.raises(DecompositionError, match="at most ghost_width"):
        Halo(dec, x, width=0.25)
    with pytest.raises(DecompositionError):
        Halo(dec, x, width=0.0)
    with pytest.raises(DecompositionError, match=r"\(N, 3\)"):
        Halo(dec, x[:, :2])
    assert Halo(dec, x).width == 0.2 and Halo(dec, x, width=0.1).width == 0.1


def test_empty_and_nonperiodic_serial():
    dec = Decomposition(MPI.COMM_SELF, [0, 0, 0], [1, 1, 1], [F, F, F], 0.2)
    h = Halo(dec, np.random.default_rng(0).random((10, 3)))
    assert h.n_ghost == 0 and h.stages == []
    dec = Decomposition(MPI.COMM_SELF, [0, 0, 0], [1, 1, 1], [T, T, T], 0.2)
    h = Halo(dec, np.empty((0, 3)))
    assert h.n_total == 0 and h.get(np.empty(0)).shape == (0,) and h.put(np.empty((0, 2))).shape == (0, 2)


# --- MPI ----------------------------------------------------------------------------------------------------

@pytest.mark.mpi(min_size=1)
@pytest.mark.parametrize("case", sorted(CASES))
def test_pairs_mpi(comm, case):
    check_pairs_and_ghosts(comm, case)


@pytest.mark.mpi(min_size=1)
def test_pairs_mpi_narrow_halo(comm):
    """A halo narrower than the decomposition's ghost width finds exactly the pairs within its own width."""
    check_pairs_and_ghosts(comm, "zwall-box", width=0.15, ghost_width=0.25)


@pytest.mark.mpi(min_size=1)
@pytest.mark.parametrize("case", ["periodic-box", "zwall-slab", "thin-periodic"])
def test_get_and_get_many(comm, case):
    check_get(comm, case)


@pytest.mark.mpi(min_size=1)
@pytest.mark.parametrize("case", ["periodic-box", "zwall-dims-z", "thin-periodic", "thin-xwall"])
def test_put(comm, case):
    check_put(comm, case)
