"""Process-grid choice, subdomain geometry, wrapping, ownership, image shifts and error reporting."""

import numpy as np
import pytest
from mpi4py import MPI

from decomposition import Decomposition, DecompositionError
from decomposition.layout import check_dims, choose_dims

T, F = True, False


# --- layout choice (pure functions, reference: the rules of the spec worked out by hand) --------------------

@pytest.mark.parametrize("size, length, gw, layout, expected", [
    (4, (1.0, 1.0, 1.0), 0.2, "slab", [4, 1, 1]),      # tie: x
    (4, (1.0, 2.0, 1.0), 0.2, "slab", [1, 4, 1]),      # longest direction
    (3, (1.0, 1.0, 1.5), 0.2, "slab", [1, 1, 3]),
    (4, (1.0, 1.0, 1.0), 0.2, "box", [2, 2, 1]),       # MPI.Compute_dims(4, 3)
    (8, (1.0, 1.0, 1.0), 0.2, "box", [2, 2, 2]),
    (4, (1.0, 1.0, 1.0), 0.2, "auto", [2, 2, 1]),      # a cube: same as box
    (4, (1.0, 1.0, 0.3), 0.2, "auto", [2, 2, 1]),      # z too thin to split
    (4, (0.3, 1.0, 1.0), 0.2, "auto", [1, 2, 2]),      # x too thin to split
    (2, (1.0, 2.0, 1.0), 0.2, "auto", [1, 2, 1]),      # the larger factor goes to the longer direction
    (9, (2.4, 0.6, 0.1), 0.25, "auto", [9, 1, 1]),     # box-like [3, 3] would cut y to 0.2: slab fallback
    (1, (1.0, 1.0, 1.0), 0.2, "auto", [1, 1, 1]),
])
def test_choose_dims(size, length, gw, layout, expected):
    assert choose_dims(size, np.array(length), gw, layout) == expected


@pytest.mark.parametrize("size, dims, expected", [(4, (1, 0, 1), [1, 4, 1]), (6, (0, 0, 1), [3, 2, 1]),
                                                  (4, (2, 2, 1), [2, 2, 1]), (4, (0, 0, 0), [2, 2, 1])])
def test_explicit_dims(size, dims, expected):
    assert choose_dims(size, np.ones(3), 0.1, "slab", dims) == expected


@pytest.mark.parametrize("size, dims", [(4, (2, 1, 1)), (4, (2, 2, 2)), (4, (3, 0, 0)), (4, (1, 1)),
                                        (4, (-1, 0, 0))])
def test_explicit_dims_mismatch(size, dims):
    with pytest.raises(DecompositionError):
        choose_dims(size, np.ones(3), 0.1, "auto", dims)


def test_check_dims_messages():
    with pytest.raises(DecompositionError, match=r"direction x.*0\.25.*0\.3"):
        check_dims([4, 1, 1], np.ones(3), (F, F, F), 0.3)
    with pytest.raises(DecompositionError, match=r"direction z: periodic box length 0\.2 .*0\.3"):
        check_dims([1, 1, 1], np.array([1.0, 1.0, 0.2]), (T, T, T), 0.3)
    check_dims([1, 1, 1], np.array([1.0, 1.0, 0.2]), (T, T, F), 0.3)  # a thin wall-bounded direction is fine


# --- single rank ------------------------------------------------------------------------------------------

def test_serial_attributes():
    d = Decomposition(MPI.COMM_SELF, [0.0, -1.0, 2.0], [1.0, 1.0, 2.5], [T, F, T], 0.2)
    assert d.dims == (1, 1, 1) and d.coords == (0, 0, 0) and d.rank == 0 and d.size == 1
    assert d.periodic == (True, False, True) and d.ghost_width == 0.2
    np.testing.assert_array_equal(d.length, [1.0, 2.0, 0.5])
    np.testing.assert_array_equal(d.sub_lo, d.lo)
    np.testing.assert_array_equal(d.sub_hi, d.hi)
    assert all(a.dtype == np.float64 for a in (d.lo, d.hi, d.length, d.sub_lo, d.sub_hi))
    assert d.comm.Get_topology() == MPI.CART and d.comm.Get_topo()[0] == [1, 1, 1]


@pytest.mark.parametrize("kwargs, pattern", [
    (dict(lo=[0, 0, 0], hi=[1, 1, 0.2], periodic=[T, T, T], ghost_width=0.3), "direction z: periodic"),
    (dict(lo=[0, 0, 0], hi=[1, 0, 1], periodic=[T, T, T], ghost_width=0.1), "direction y: hi"),
    (dict(lo=[0, 0], hi=[1, 1], periodic=[T, T, T], ghost_width=0.1), "lo must have 3"),
    (dict(lo=[0, 0, 0], hi=[1, 1, 1], periodic=[T, T], ghost_width=0.1), "periodic must have 3"),
    (dict(lo=[0, 0, 0], hi=[1, 1, 1], periodic=[T, T, T], ghost_width=0.0), "ghost_width must be positive"),
    (dict(lo=[0, 0, 0], hi=[1, 1, 1], periodic=[T, T, T], ghost_width=0.1, layout="cubes"), "unknown layout"),
    (dict(lo=[0, 0, 0], hi=[1, 1, 1], periodic=[T, T, T], ghost_width=0.1, dims=(2, 1, 1)), "product"),
])
def test_serial_errors(kwargs, pattern):
    with pytest.raises(DecompositionError, match=pattern):
        Decomposition(MPI.COMM_SELF, **kwargs)


def test_thin_wall_direction_is_allowed():
    d = Decomposition(MPI.COMM_SELF, [0, 0, 0], [1, 1, 0.2], [T, T, F], 0.3)
    assert d.dims == (1, 1, 1)


def test_wrap_in_place_and_round_off():
    """Reference: x - k L with the integer k chosen by hand; in-range values must stay bit-identical."""
    d = Decomposition(MPI.COMM_SELF, [0.1, 0.0, -1.0], [1.1, 2.0, 1.0], [T, T, F], 0.2)
    x = np.array([[0.1 - 1e-17, 0.0 - 1e-300, 5.0],      # round-off: mod returns exactly L
                  [3.7, -3.5, -7.0],
                  [0.3, 1.9999999999999998, 0.5],     # inside: untouched
                  [1.1, 2.0, 1.0]])                   # hi wraps to lo
    before = x.copy()
    out = d.wrap(x)
    assert out is x
    np.testing.assert_array_equal(x[:, 2], before[:, 2])                  # non-periodic: untouched
    np.testing.assert_array_equal(x[2], before[2])
    np.testing.assert_allclose(x[1, :2], [3.7 - 3.0, -3.5 + 4.0], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(x[3, :2], [0.1, 0.0])
    assert np.all((x[:, :2] >= d.lo[:2]) & (x[:, :2] < d.hi[:2]))


def test_wrap_random_is_in_box():
    d = Decomposition(MPI.COMM_SELF, [-0.3, 0.0, 0.0], [0.7, 1.0, 3.0], [T, T, T], 0.2)
    rng = np.random.default_rng(0)
    x = rng.normal(scale=5.0, size=(10000, 3))
    ref = d.lo + np.mod(x - d.lo, d.length)
    d.wrap(x)
    assert np.all((x >= d.lo) & (x < d.hi))
    np.testing.assert_allclose(x, np.where(ref >= d.hi, d.lo, ref), rtol=0, atol=1e-12)


def test_owner_serial_and_image_shift():
    d = Decomposition(MPI.COMM_SELF, [0, 0, 0], [1, 2, 3], [T, F, T], 0.2)
    x = np.array([[0.5, 0.5, 0.5], [-0.5, 9.0, -1.0]])
    np.testing.assert_array_equal(d.owner(x), [0, 0])
    assert d.owner(np.empty((0, 3))).shape == (0,)
    pos, vel = d.image_shift(1, +1)
    np.testing.assert_array_equal(pos, [0.0, 2.0, 0.0])
    np.testing.assert_array_equal(vel, np.zeros(3))
    pos, vel = d.image_shift(2, -1)
    np.testing.assert_array_equal(pos, [0.0, 0.0, -3.0])
    with pytest.raises(DecompositionError):
        d.image_shift(0, 2)


# --- several ranks ------------------------------------------------------------------------------------------

@pytest.mark.mpi(min_size=1)
@pytest.mark.parametrize("kwargs", [dict(layout="slab"), dict(layout="box"), dict(layout="auto"),
                                    dict(dims=(1, 0, 1))])
def test_subdomains_tile_the_box(comm, kwargs):
    """Reference: the box volume, the spec's rules for dims, and cart coordinates -> rank from MPI."""
    d = Decomposition(comm, [-1.0, 0.0, 0.5], [1.0, 1.0, 1.5], [T, F, T], 0.2, **kwargs)
    assert int(np.prod(d.dims)) == comm.Get_size() and d.size == comm.Get_size()
    if kwargs.get("layout") == "slab":
        assert d.dims == (comm.Get_size(), 1, 1)
    if kwargs.get("layout") == "box":
        assert list(d.dims) == MPI.Compute_dims(comm.Get_size(), 3)
    if "dims" in kwargs:
        assert d.dims == (1, comm.Get_size(), 1)
    row = np.concatenate([d.sub_lo, d.sub_hi, d.coords]).reshape(1, 9)
    allrows = d.gather_rows(row, root=0)
    ok = True
    if d.rank == 0:
        vol = np.prod(allrows[:, 3:6] - allrows[:, :3], axis=1)
        ok &= bool(np.isclose(vol.sum(), np.prod(d.length), rtol=1e-12))
        ok &= len({tuple(c) for c in allrows[:, 6:]}) == d.size
        ok &= bool(np.all(allrows[:, :3] >= d.lo) and np.all(allrows[:, 3:6] <= d.hi))
    centre = 0.5 * (d.sub_lo + d.sub_hi)
    assert d.owner(centre[None, :])[0] == d.rank
    assert d.comm.Get_cart_rank(list(d.coords)) == d.rank
    assert ok


@pytest.mark.mpi(min_size=2)
def test_owner_clamps_outside_walls(comm):
    """Reference: the cart rank of the edge coordinates, from MPI's Get_cart_rank."""
    d = Decomposition(comm, [0, 0, 0], [1, 1, 1], [T, T, F], 0.1, dims=(1, 1, 0))
    x = np.array([[0.5, 0.5, -0.01], [0.5, 0.5, 1.0], [0.5, 0.5, 1.7], [1.5, -0.5, 0.5]])
    got = d.owner(x)
    pz = d.dims[2]
    assert got[0] == d.comm.Get_cart_rank([0, 0, 0])
    assert got[1] == got[2] == d.comm.Get_cart_rank([0, 0, pz - 1])
    assert got[3] == d.owner(np.array([[0.5, 0.5, 0.5]]))[0]   # periodic x, y wrapped first


@pytest.mark.mpi(min_size=2)
def test_thin_slab_raises_on_every_rank(comm):
    """4 ranks in a box of length 1 (here 0.25 per rank for any size) with ghost width 0.3 must fail."""
    n = comm.Get_size()
    with pytest.raises(DecompositionError, match=r"direction x: .*0\.25 wide.*0\.3"):
        Decomposition(comm, [0, 0, 0], [0.25 * n] * 3, [F, F, F], 0.3, layout="slab")
    with pytest.raises(DecompositionError, match="product"):
        Decomposition(comm, [0, 0, 0], [1, 1, 1], [T, T, T], 0.1, dims=(n + 1, 1, 1))


@pytest.mark.mpi(min_size=2)
def test_auto_does_not_split_thin_direction(comm):
    d = Decomposition(comm, [0, 0, 0], [1.0, 1.0, 0.3], [T, T, T], 0.2, layout="auto")
    assert d.dims[2] == 1
    assert all(d.length[i] / d.dims[i] >= 0.2 for i in range(3))
