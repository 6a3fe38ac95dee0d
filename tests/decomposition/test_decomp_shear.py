"""Lees-Edwards boundaries in the decomposition: ghost images, velocity jumps, wrapping and migration.

Reference: the Lees-Edwards image set written out directly (Lees & Edwards 1972): the image k boxes up the
gradient direction z sits at (x + k s, y, z + k L_z) with s = rate L_z t, x wrapped, and moves with
v_x + k rate L_z; every image of every particle within the ghost width of a subdomain must be a ghost of
that subdomain, once, with that position and velocity.
"""

import itertools
import math

import numpy as np
import pytest
from mpi4py import MPI

from decomposition import Decomposition, DecompositionError, Halo, LeesEdwards, migrate

T = True
L = np.array([1.0, 0.8, 1.2])
W = 0.2
RATE = 0.7


def images(dec, x, v):
    """Every Lees-Edwards image (not the particle itself) of the global rows x, v: positions, velocities,
    ids."""
    s, jump = dec.shear_offset(), RATE * L[2]
    out_x, out_v, out_id = [], [], []
    for kz, ky, kx in itertools.product((-1, 0, 1), repeat=3):
        if kx == ky == kz == 0:
            continue
        y = x.copy()
        y[:, 2] += kz * L[2]
        y[:, 0] = np.mod(y[:, 0] + kz * s, L[0]) + kx * L[0]
        y[:, 1] += ky * L[1]
        u = v.copy()
        u[:, 0] += kz * jump
        out_x.append(y)
        out_v.append(u)
        out_id.append(np.arange(len(x)))
    return np.concatenate(out_x), np.concatenate(out_v), np.concatenate(out_id)


def expected_ghosts(dec, x, v):
    """(positions, velocities, ids) of the rows that should be this rank's ghosts: images within W of the
    subdomain, and other ranks' particles within W of it."""
    ix, iv, iid = images(dec, x, v)
    allx = np.concatenate([x, ix])
    allv = np.concatenate([v, iv])
    alli = np.concatenate([np.arange(len(x)), iid])
    own = np.concatenate([dec.owner(x) == dec.rank, np.zeros(len(ix), bool)])
    near = np.all((allx >= dec.sub_lo - W) & (allx < dec.sub_hi + W), axis=1) & ~own
    return allx[near], allv[near], alli[near]


def _sorted(x, *more):
    order = np.lexsort(np.round(x, 9).T[::-1])
    return (x[order],) + tuple(m[order] for m in more)


def check_halo(comm, dims, t, seed=3, n=300):
    dec = Decomposition(comm, [0, 0, 0], L, (T, T, T), W, dims=dims, shear=LeesEdwards(RATE))
    dec.set_time(t)
    rng = np.random.default_rng(seed)
    x = rng.random((n, 3)) * L
    v = rng.normal(size=(n, 3))
    mine = np.flatnonzero(dec.owner(x) == dec.rank)
    halo = Halo(dec, x[mine])
    gx = halo.x[halo.n_owned:]
    gv = halo.get(v[mine], "velocity")[halo.n_owned:]
    gid = halo.get(mine)[halo.n_owned:]
    ex, ev, eid = expected_ghosts(dec, x, v)
    # the halo may add images beyond W in directions it copies whole; compare those within W of the box
    keep = np.all((gx >= dec.sub_lo - W) & (gx < dec.sub_hi + W), axis=1)
    gx, gv, gid = _sorted(gx[keep], gv[keep], gid[keep])
    ex, ev, eid = _sorted(ex, ev, eid)
    assert gx.shape == ex.shape, (gx.shape, ex.shape)
    np.testing.assert_allclose(gx, ex, atol=1e-12)
    np.testing.assert_allclose(gv, ev, atol=1e-12)
    np.testing.assert_array_equal(gid, eid)
    return dec, len(gx)


@pytest.mark.parametrize("t", [0.0, 0.37, 2.9])
def test_sheared_halo_serial(t):
    """One rank: the periodic self-images slide by the wrapped offset and carry the velocity jump."""
    dec, n = check_halo(MPI.COMM_SELF, None, t)
    assert n > 0 and 0.0 <= dec.shear_offset() < L[0]


@pytest.mark.mpi(min_size=2)
@pytest.mark.parametrize("dims", [(1, 1, 0), (1, 0, 1), None])
@pytest.mark.parametrize("t", [0.0, 0.61])
def test_sheared_halo_mpi(comm, dims, t):
    """Any split that leaves the flow direction whole: along the gradient (across the shear boundary between
    ranks), along the vorticity, or the automatic grid."""
    dec, _ = check_halo(comm, dims, t)
    assert dec.dims[0] == 1


def test_shear_refuses_a_split_flow_direction_and_a_closed_box():
    one = Decomposition(MPI.COMM_SELF, [0, 0, 0], L, (T, T, T), W, dims=(1, 1, 1), shear=LeesEdwards(1.0))
    with pytest.raises(DecompositionError, match="split the flow direction x"):
        one._sheared_dims(2, "auto", (2, 1, 1))
    with pytest.raises(DecompositionError, match="needs direction z periodic"):
        Decomposition(MPI.COMM_SELF, [0, 0, 0], L, (T, T, False), W, shear=LeesEdwards(1.0))
    with pytest.raises(DecompositionError, match="both x"):
        LeesEdwards(1.0, flow=0, gradient=0)
    with pytest.raises(DecompositionError, match="finite"):
        LeesEdwards(float("nan"))
    dec = Decomposition(MPI.COMM_SELF, [0, 0, 0], L, (T, T, T), W, shear=LeesEdwards(1.0))
    for layout in ("auto", "slab", "box"):
        assert dec._sheared_dims(4, layout, None)[0] == 1


def test_wrap_crossing_the_shear_boundary():
    """A row leaving through the top re-enters at the bottom shifted back by the offset, slower by the jump;
    one leaving through the bottom the opposite; without a velocity array a crossing is refused."""
    dec = Decomposition(MPI.COMM_SELF, [0, 0, 0], L, (T, T, T), W, shear=LeesEdwards(RATE))
    dec.set_time(0.5)
    s, jump = dec.shear_offset(), RATE * L[2]
    assert s == pytest.approx(RATE * L[2] * 0.5)
    x = np.array([[0.1, 0.2, L[2] + 0.05], [0.9, 0.3, -0.02], [0.5, 0.5, 0.5]])
    v = np.zeros((3, 3))
    dec.wrap(x, v)
    np.testing.assert_allclose(x[0], [np.mod(0.1 - s, L[0]), 0.2, 0.05], atol=1e-14)
    np.testing.assert_allclose(x[1], [np.mod(0.9 + s, L[0]), 0.3, L[2] - 0.02], atol=1e-14)
    np.testing.assert_allclose(v[:, 0], [-jump, jump, 0.0])
    with pytest.raises(DecompositionError, match="no velocity"):
        dec.wrap(np.array([[0.1, 0.2, -0.1]]))


@pytest.mark.mpi(min_size=1)
def test_migrate_across_the_shear_boundary(comm):
    """Rows pushed across the shear boundary arrive at their owners with the Lees-Edwards position and
    velocity (checked against `wrap` on the whole set), on any rank count."""
    dec = Decomposition(comm, [0, 0, 0], L, (T, T, T), W, dims=(1, 1, 0), shear=LeesEdwards(RATE))
    dec.set_time(1.3)
    rng = np.random.default_rng(9)
    n = 200
    x0 = rng.random((n, 3)) * L
    step = np.zeros((n, 3))
    step[:, 2] = rng.choice([-0.3, 0.3], n)
    mine = np.flatnonzero(dec.owner(x0) == dec.rank)
    out = migrate(dec, {"x": x0[mine] + step[mine], "v": np.zeros((len(mine), 3)), "gid": mine},
                  velocity_key="v")
    ref_x, ref_v = x0 + step, np.zeros((n, 3))
    dec.wrap(ref_x, ref_v)
    assert np.all(dec.owner(out["x"]) == dec.rank)
    np.testing.assert_allclose(out["x"], ref_x[out["gid"]], atol=1e-14)
    np.testing.assert_allclose(out["v"], ref_v[out["gid"]], atol=1e-14)
    assert comm.allreduce(len(out["gid"])) == n


def test_reversed_shear_keeps_the_offset_continuous():
    """`LeesEdwards.reversed`: from t on the images slide back at the same speed (the offset continuous at
    t and retracing its path, wrapped into [0, L_f)), the jump changes sign; the unreversed shear's offset
    is the same number as before the origin fields existed (rate L_g t wrapped)."""
    sh = LeesEdwards(RATE)
    length = np.asarray(L, dtype=float)
    assert sh.offset(length, 0.7) == math.fmod(RATE * length[2] * 0.7, length[0]) % length[0]
    back = sh.reversed(length, 0.7)
    assert back.jump(length) == -sh.jump(length)
    assert back.offset(length, 0.7) == pytest.approx(sh.offset(length, 0.7), abs=1e-12)
    for dt in (0.1, 0.3, 0.7):
        assert back.offset(length, 0.7 + dt) == pytest.approx(sh.offset(length, 0.7 - dt), abs=1e-12)
