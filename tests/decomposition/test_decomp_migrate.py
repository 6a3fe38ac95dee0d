"""Migration against the known global particle set: conservation, fields travel with their gid, ownership."""

import numpy as np
import pytest
from mpi4py import MPI

from decomposition import Decomposition, DecompositionError, migrate

T, F = True, False
LO = np.array([-0.5, 0.0, 1.0])
HI = LO + np.array([1.0, 0.8, 1.2])
N = 600


def fields_for(gid, x):
    """One field of each kind the physics migrates, every one a known function of the gid."""
    return {"x": x, "gid": gid.astype(np.int64), "flag": (gid % 7).astype(np.int8),
            "tau": np.outer(gid, np.arange(6.0)) + 0.25, "wall": gid % 2 == 0,
            "count": (3 * gid).astype(np.int32), "unused": None}


def check_fields(out, gid):
    """Each field equals its function of the travelling gid, with dtypes and trailing shapes preserved."""
    ref = fields_for(gid, out["x"])
    assert out.keys() == ref.keys() and out["unused"] is None
    for key in ("gid", "flag", "tau", "wall", "count"):
        assert out[key].dtype == ref[key].dtype and out[key].shape == ref[key].shape
        np.testing.assert_array_equal(out[key], ref[key])


def wrapped_reference(dec, y):
    """Single-image wrap (|displacement| < L): y + L below lo, y - L at or above hi, periodic only."""
    y = y.copy()
    for d in range(3):
        if dec.periodic[d]:
            y[:, d] = np.where(y[:, d] < dec.lo[d], y[:, d] + dec.length[d],
                               np.where(y[:, d] >= dec.hi[d], y[:, d] - dec.length[d], y[:, d]))
    return y


def all_ok(comm, ok):
    flag = np.array([1 if ok else 0], dtype=np.int64)
    comm.Allreduce(MPI.IN_PLACE, flag, op=MPI.MIN)
    return bool(flag[0])


def check_random_migration(comm, periodic, layout, seed):
    """Displace owned particles by up to half a subdomain (crossing periodic boundaries), then migrate."""
    dec = Decomposition(comm, LO, HI, periodic, 0.05, layout=layout)
    rng = np.random.default_rng(seed)
    xg = LO + rng.random((N, 3)) * (HI - LO)
    disp = (2.0 * rng.random((N, 3)) - 1.0) * 0.5 * dec.length / np.array(dec.dims)
    mine = np.flatnonzero(dec.owner(xg) == dec.rank)
    fields = fields_for(mine, xg[mine] + disp[mine])
    x_in = fields["x"].copy()
    out = migrate(dec, fields)
    g = out["gid"]

    np.testing.assert_array_equal(fields["x"], x_in)                      # the input is not modified
    check_fields(out, g)
    np.testing.assert_allclose(out["x"], wrapped_reference(dec, xg[g] + disp[g]), rtol=0, atol=1e-12)
    per = np.array(dec.periodic)
    assert np.all((out["x"][:, per] >= dec.lo[per]) & (out["x"][:, per] < dec.hi[per]))
    assert np.all(dec.owner(out["x"]) == dec.rank)
    # Kept rows first in their original order, then received rows by source rank (each source in gid order).
    stay = mine[dec.owner(dec.wrap(xg[mine] + disp[mine])) == dec.rank]
    np.testing.assert_array_equal(g[:len(stay)], stay)
    received = g[len(stay):]
    src = dec.owner(xg[received])
    assert np.all(np.diff(src) >= 0) and not np.isin(dec.rank, src).any()
    assert all(np.all(np.diff(received[src == r]) > 0) for r in np.unique(src))

    assert dec.sum_int(len(g)) == N
    everyone = dec.gather_rows(g, root=0)
    ok = dec.rank != 0 or np.array_equal(np.sort(everyone), np.arange(N))  # no particle lost or doubled
    assert all_ok(dec.comm, ok)
    return dec, out


# --- serial -------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("periodic", [(T, T, T), (T, T, F)])
def test_migrate_serial(periodic):
    dec, out = check_random_migration(MPI.COMM_SELF, periodic, "box", seed=3)
    np.testing.assert_array_equal(out["gid"], np.arange(N))                # one rank: order unchanged


def test_migrate_serial_returns_new_arrays():
    dec = Decomposition(MPI.COMM_SELF, LO, HI, (T, T, T), 0.1)
    gid = np.arange(5)
    fields = fields_for(gid, LO + np.full((5, 3), 0.3))
    out = migrate(dec, fields)
    assert all(not np.shares_memory(out[k], fields[k]) for k in fields if fields[k] is not None)
    empty = migrate(dec, fields_for(np.arange(0), np.empty((0, 3))))
    assert empty["x"].shape == (0, 3) and empty["tau"].shape == (0, 6) and empty["wall"].dtype == bool


def test_migrate_bad_fields():
    dec = Decomposition(MPI.COMM_SELF, LO, HI, (T, T, T), 0.1)
    with pytest.raises(DecompositionError, match="no position"):
        migrate(dec, {"gid": np.arange(3)})
    with pytest.raises(DecompositionError, match="'gid' has shape"):
        migrate(dec, {"x": np.zeros((3, 3)), "gid": np.arange(4)})
    out = migrate(dec, {"pos": LO + np.zeros((2, 3))}, position_key="pos")
    assert out["pos"].shape == (2, 3)


# --- MPI ----------------------------------------------------------------------------------------------------

@pytest.mark.mpi(min_size=1)
@pytest.mark.parametrize("periodic", [(T, T, T), (T, T, F)])
@pytest.mark.parametrize("layout", ["box", "slab"])
def test_migrate_random_displacements(comm, periodic, layout):
    check_random_migration(comm, periodic, layout, seed=11)


@pytest.mark.mpi(min_size=1)
def test_migrate_from_root_and_idempotent(comm):
    """All particles start on rank 0 (N = 0 elsewhere), then each rank holds owner == rank; again: no-op."""
    dec = Decomposition(comm, LO, HI, (T, F, T), 0.05, layout="box")
    xg = LO + np.random.default_rng(4).random((N, 3)) * (HI - LO)
    gid = np.arange(N) if dec.rank == 0 else np.arange(0)
    out = migrate(dec, fields_for(gid, xg[gid]))
    check_fields(out, out["gid"])
    np.testing.assert_array_equal(out["gid"], np.flatnonzero(dec.owner(xg) == dec.rank))
    again = migrate(dec, out)
    for key in ("x", "gid", "flag", "tau", "wall", "count"):
        np.testing.assert_array_equal(again[key], out[key])


@pytest.mark.mpi(min_size=1)
def test_migrate_without_copy(comm):
    """copy=False gives the same rows as the default; where no row leaves or arrives on any rank it hands
    back the caller's own arrays (the simulation's step: no copy of the state), else new ones."""
    dec = Decomposition(comm, LO, HI, (T, F, T), 0.05, layout="box")
    xg = LO + np.random.default_rng(5).random((N, 3)) * (HI - LO)
    gid = np.arange(comm.rank, N, comm.size)
    moved = migrate(dec, fields_for(gid, xg[gid]), copy=False)
    ref = migrate(dec, fields_for(gid, xg[gid]))
    for key in ref:
        np.testing.assert_array_equal(moved[key], ref[key])
    check_fields(moved, moved["gid"])
    settled = {k: v.copy() for k, v in ref.items() if v is not None}
    again = migrate(dec, settled, copy=False)  # every row is home: nothing moves anywhere
    assert all(again[k] is settled[k] for k in settled)
    default = migrate(dec, settled)
    assert all(not np.shares_memory(default[k], settled[k]) for k in settled)


@pytest.mark.mpi(min_size=2)
def test_exchange_rows_to_chosen_ranks():
    """`exchange_rows` sends each row to the rank the caller names (here: blocks of gid, as the output
    writer does): every row arrives once, with every field, and nothing else moves."""
    from decomposition import exchange_rows

    comm = MPI.COMM_WORLD
    dec = Decomposition(comm, LO, HI, (T, T, T), 0.1)
    rng = np.random.default_rng(7 + comm.rank)
    gid = np.arange(comm.rank, N, comm.size)
    rng.shuffle(gid)
    x = LO + rng.random((len(gid), 3)) * (HI - LO)
    dest = gid * comm.size // N
    out = exchange_rows(dec, fields_for(gid, x), dest)
    assert "unused" not in out  # None fields are left out
    mine = np.sort(out["gid"])
    assert np.array_equal(mine, np.arange(N)[(np.arange(N) * comm.size // N) == comm.rank])
    ref = fields_for(out["gid"], out["x"])
    for key in ("flag", "tau", "wall", "count"):
        np.testing.assert_array_equal(out[key], ref[key])
    with pytest.raises(DecompositionError, match="outside"):
        exchange_rows(dec, {"gid": gid}, np.full(len(gid), comm.size))
