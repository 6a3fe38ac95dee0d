"""Sphere boundary shells and rigid-body kinematics (references: physics.md 3.4, 3.5, 6 and exact results)."""

import numpy as np
import pytest

from sphve.bodies.rigid import (
    advance_orientation,
    body_positions,
    force_torque,
    quat_from_rotation_vector,
    quat_mul,
    quat_normalise,
    quat_rotate,
    sphere_mass_inertia,
    surface_velocity,
)
from sphve.bodies.shells import fluid_inside, shell_radii, sphere_shell_offsets
from sphve.core.geometry import minimum_image


def _random_quats(rng, n):
    return quat_normalise(rng.normal(size=(n, 4)))


# ---------------------------------------------------------------- shells


@pytest.mark.parametrize("res", [5, 10, 15])
def test_shell_counts_match_area_sum(res):
    # Reference: physics.md 3.4, 4 pi sum_m (r_m/dx)^2 = 518, 4178, 14121 (PoF18: ~520, 4180, 14130).
    dx = 0.1
    off = sphere_shell_offsets(res * dx, dx)
    ref = 4.0 * np.pi * sum((res - m + 0.5) ** 2 for m in range(1, res + 1))
    shallow = sphere_shell_offsets(res * dx, dx, depth=4 * dx)
    print(f"res={res}: {len(off)} boundary particles (area sum {ref:.0f}), {len(shallow)} with depth=4dx")
    assert abs(len(off) / ref - 1.0) < 0.02


@pytest.mark.parametrize("placement", ["rings", "fibonacci"])
@pytest.mark.parametrize("res", [5, 10])
def test_points_lie_on_shells_and_centre_of_mass_is_zero(res, placement):
    # Reference: by construction every point is at some r_m = a - (m - 1/2) dx; both placements have zero
    # mean (rings by symmetry, fibonacci shells are balanced).
    dx, a = 0.25, 0.25 * res
    off = sphere_shell_offsets(a, dx, placement=placement)
    r = np.linalg.norm(off, axis=1)
    radii = a - (np.arange(1, res + 1) - 0.5) * dx
    assert np.min(np.abs(r[:, None] - radii[None, :]), axis=1).max() < 1e-12
    assert np.abs(off.mean(axis=0)).max() < 1e-3 * dx


@pytest.mark.parametrize("placement", ["rings", "fibonacci"])
def test_shell_nearest_neighbour_spacing(placement):
    # Reference: the placement targets a spacing dx along the polar and azimuthal directions (the spiral
    # keeps the rings' count per shell, so its mean spacing is the same).
    dx, a = 1.0, 10.0
    off = sphere_shell_offsets(a, dx, placement=placement)
    r = np.linalg.norm(off, axis=1)
    for rm in a - (np.arange(1, 11) - 0.5) * dx:  # every shell, 0.71 dx (5 points at r = dx/2) to 1.03 dx
        pts = off[np.abs(r - rm) < 1e-9]
        d = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=-1)
        np.fill_diagonal(d, np.inf)
        nn = d.min(axis=1)
        assert 0.6 * dx <= nn.min() and nn.max() <= 1.4 * dx, (rm, nn.min(), nn.max())


@pytest.mark.parametrize("placement", ["rings", "fibonacci"])
def test_depth_keeps_only_outer_shells(placement):
    # Reference: physics.md 3.4 ([BCAM-CUDA]) keeps shells with r_m > a - r_cut; here r_cut = 4 dx.
    dx, a = 0.5, 5.0
    full = sphere_shell_offsets(a, dx, placement=placement)
    part = sphere_shell_offsets(a, dx, depth=4 * dx, placement=placement)
    np.testing.assert_array_equal(part, full[:len(part)])  # the same outer shells, the same points
    r_part = np.unique(np.round(np.linalg.norm(part, axis=1), 9))
    np.testing.assert_allclose(np.sort(r_part)[::-1], a - (np.arange(1, 5) - 0.5) * dx, atol=1e-9)
    r_full = np.linalg.norm(full, axis=1)
    assert len(part) == np.count_nonzero(r_full > a - 4 * dx)
    np.testing.assert_allclose(shell_radii(a, dx, 4 * dx), a - (np.arange(1, 5) - 0.5) * dx)


@pytest.mark.parametrize("placement", ["rings", "fibonacci"])
def test_tiny_sphere_is_one_centre_point(placement):
    # Reference: round(pi r_1/dx) = 0 for a = 0.6 dx (r_1 = 0.1 dx), so the single shell degenerates to R.
    off = sphere_shell_offsets(0.6, 1.0, placement=placement)
    np.testing.assert_array_equal(off, np.zeros((1, 3)))


@pytest.mark.parametrize("res", [4, 10])
def test_fibonacci_shells_are_balanced_and_keep_the_ring_counts(res):
    # Reference: the fibonacci placement puts the rings' number of points on each shell, and every shell of
    # 32 points or more has zero mean and the isotropic second moment r^2 I / 3 (to 1e-12), so a uniform
    # pressure gives no force and no anisotropic stress; the shells share no axis (their turns differ).
    dx, a = 0.25, 0.25 * res
    fib = sphere_shell_offsets(a, dx, placement="fibonacci")
    rings = sphere_shell_offsets(a, dx, placement="rings")
    r_f, r_r = np.linalg.norm(fib, axis=1), np.linalg.norm(rings, axis=1)
    turns = []
    for rm in shell_radii(a, dx):
        p = fib[np.abs(r_f - rm) < 1e-9]
        assert len(p) == np.count_nonzero(np.abs(r_r - rm) < 1e-9)
        if len(p) >= 32:
            np.testing.assert_allclose(p.mean(axis=0), 0.0, atol=1e-12 * rm)
            np.testing.assert_allclose(p.T @ p / len(p), rm**2 * np.eye(3) / 3, atol=1e-12 * rm**2)
        turns.append(p[0] / rm)
    assert np.min(np.abs(np.diff(np.array(turns), axis=0)).max(axis=1)) > 1e-3  # first points differ


def test_shell_offsets_are_fresh_arrays():
    # Reference: the offsets are cached per sphere size; a caller changing its copy must not change others.
    a = sphere_shell_offsets(1.0, 0.25, placement="fibonacci")
    a[:] = 0.0
    assert np.abs(sphere_shell_offsets(1.0, 0.25, placement="fibonacci")).max() > 0.5
    with pytest.raises(ValueError, match="cube"):
        sphere_shell_offsets(1.0, 0.25, placement="cube")


def test_fluid_inside_across_periodic_boundary():
    # Reference: direct distance test on the sphere shifted to the box centre (translation invariance).
    dx, box = 1.0, np.array([12.0, 10.0, 8.0])
    per = (True, False, True)
    k = [np.arange(int(n)) for n in box]
    lat = (np.stack(np.meshgrid(*k, indexing="ij"), -1).reshape(-1, 3) + 0.5) * dx
    centre = np.array([0.3, 5.0, 7.6])
    mask = fluid_inside(lat, centre, 2.5, box, per)
    shift = np.array([6.0, 0.0, -4.0])
    shifted = (lat + shift) % np.where(per, box, np.inf)
    ref = np.linalg.norm(shifted - (centre + shift), axis=1) <= 2.5
    np.testing.assert_array_equal(mask, ref)
    assert mask.sum() > 0
    # Without periodicity the sphere loses the sites on the far side of x = 0 and z = L.
    assert fluid_inside(lat, centre, 2.5).sum() < mask.sum()


# ---------------------------------------------------------------- rigid-body kinematics


def test_sphere_mass_inertia():
    # Reference: physics.md 6, M = rho 4/3 pi a^3, I = 2/5 M a^2.
    m, i = sphere_mass_inertia(2.0, 3.0)
    assert m == pytest.approx(2.0 * 4.0 / 3.0 * np.pi * 27.0, rel=1e-15)
    assert i == pytest.approx(0.4 * m * 9.0, rel=1e-15)


def test_quaternion_product_associative_and_inverse_rotation():
    # Reference: the Hamilton product is associative; a rotation by -phi undoes one by phi exactly.
    rng = np.random.default_rng(1)
    p, q, s = _random_quats(rng, 3)
    np.testing.assert_allclose(quat_mul(quat_mul(p, q), s), quat_mul(p, quat_mul(q, s)), atol=1e-15)
    phi = rng.normal(size=(5, 3))
    ident = quat_mul(quat_from_rotation_vector(-phi), quat_from_rotation_vector(phi))
    np.testing.assert_allclose(ident, np.tile([1.0, 0, 0, 0], (5, 1)), atol=1e-15)
    v = rng.normal(size=(7, 3))
    back = quat_rotate(quat_from_rotation_vector(-phi[0]), quat_rotate(quat_from_rotation_vector(phi[0]), v))
    np.testing.assert_allclose(back, v, atol=1e-14)


def test_rotation_vector_quarter_turn_and_small_angles():
    # Reference: a rotation by pi/2 about z maps x to y; tiny angles match the first-order quaternion.
    q = quat_from_rotation_vector([0.0, 0.0, np.pi / 2])
    np.testing.assert_allclose(quat_rotate(q, np.array([[1.0, 0, 0]])), [[0.0, 1.0, 0.0]], atol=1e-15)
    np.testing.assert_array_equal(quat_from_rotation_vector(np.zeros(3)), [1.0, 0, 0, 0])
    phi = np.array([1e-5, -2e-5, 3e-5])
    a = np.linalg.norm(phi)
    exact = np.concatenate([[np.cos(a / 2)], np.sin(a / 2) / a * phi])
    np.testing.assert_allclose(quat_from_rotation_vector(phi), exact, rtol=0, atol=1e-18)
    phi = np.array([0.9e-3, 0.0, 0.0])  # just below the series switch, compared with the closed form
    np.testing.assert_allclose(quat_from_rotation_vector(phi), [np.cos(0.45e-3), np.sin(0.45e-3), 0, 0],
                               rtol=0, atol=1e-17)


def test_advance_orientation_constant_omega():
    # Reference: N steps at constant omega equal one rotation by omega N dt (same-axis rotations commute).
    rng = np.random.default_rng(2)
    q0 = _random_quats(rng, 1)[0]
    omega, dt, n = np.array([0.3, -1.1, 0.7]), 1e-3, 2000
    q = q0.copy()
    for _ in range(n):
        q = advance_orientation(q, omega, dt)
    ref = quat_mul(quat_from_rotation_vector(omega * n * dt), q0)
    sign = np.sign(np.dot(q, ref))
    np.testing.assert_allclose(q, sign * ref, atol=1e-12)
    assert abs(np.linalg.norm(q) - 1.0) < 1e-15


def test_body_positions_preserve_distances():
    # Reference: a rigid motion keeps every |r_j - R| and all pairwise distances.
    rng = np.random.default_rng(3)
    off = sphere_shell_offsets(2.0, 0.5)
    R = np.array([1.0, -2.0, 0.5])
    pos = body_positions(R, _random_quats(rng, 1)[0], off)
    np.testing.assert_allclose(np.linalg.norm(pos - R, axis=1), np.linalg.norm(off, axis=1), atol=1e-13)
    i, j = rng.integers(0, len(off), size=(2, 50))
    np.testing.assert_allclose(np.linalg.norm(pos[i] - pos[j], axis=1),
                               np.linalg.norm(off[i] - off[j], axis=1), atol=1e-13)


def test_surface_velocity_rotation_about_z():
    # Reference: Omega z x (a x) = Omega a y, plus the translation V.
    a, om = 1.5, 2.0
    u = surface_velocity(np.array([0.1, 0.0, -0.2]), np.array([0.0, 0.0, om]), np.array([3.0, 3.0, 3.0]),
                         np.array([[3.0 + a, 3.0, 3.0]]))
    np.testing.assert_allclose(u, [[0.1, om * a, -0.2]], atol=1e-15)
    # Same point wrapped through a periodic x boundary gives the same velocity with the minimum image.
    box, per = np.array([4.0, 10.0, 10.0]), (True, False, False)
    uw = surface_velocity(np.array([0.1, 0.0, -0.2]), np.array([0.0, 0.0, om]), np.array([3.0, 3.0, 3.0]),
                          np.array([[3.0 + a - 4.0, 3.0, 3.0]]), box, per)
    np.testing.assert_allclose(uw, u, atol=1e-15)


def test_minimum_image_range():
    # Reference: the wrapped vector lies in [-L/2, L/2) and differs from dr by a multiple of L.
    box, per = np.array([2.0, 3.0, 4.0]), (True, True, False)
    dr = np.array([[1.0, -1.5, 7.0], [-1.0, 1.5, -7.0], [5.3, -4.4, 0.1]])
    w = minimum_image(dr, box, per)
    np.testing.assert_allclose(w, [[-1.0, -1.5, 7.0], [-1.0, -1.5, -7.0], [-0.7, -1.4, 0.1]], atol=1e-14)


def test_force_torque_pure_couple_and_periodic_straddle():
    # Reference: forces +f at R + d and -f at R - d give F = 0 and T = 2 d x f exactly.
    box, per = np.array([10.0, 10.0, 10.0]), (True, True, True)
    d, f = np.array([1.5, 0.0, 0.2]), np.array([0.0, 2.0, 0.0])
    R = np.array([5.0, 5.0, 5.0])
    pos = np.array([R + d, R - d])
    forces = np.array([f, -f])
    ft = force_torque(pos, forces, R, box, per)
    np.testing.assert_allclose(ft[:3], 0.0, atol=1e-15)
    np.testing.assert_allclose(ft[3:], 2.0 * np.cross(d, f), atol=1e-14)
    # A body straddling x = 0: R near 0, the point at R - d wraps to the far side of the box.
    R2 = np.array([0.5, 5.0, 9.9])
    pos2 = np.mod(np.array([R2 + d, R2 - d]), box)
    assert pos2[:, 0].max() > 8.5 and pos2[:, 2].min() < 1.0
    ft2 = force_torque(pos2, forces, R2, box, per)
    np.testing.assert_allclose(ft2, ft, atol=1e-13)
    # Without the minimum image the wrapped offset would give a wrong torque.
    assert np.abs(force_torque(pos2, forces, R2)[3:] - ft[3:]).max() > 1.0
    # Shell of a rotated body under random forces, moved so that it straddles the x = 0 and z = L faces.
    rng = np.random.default_rng(4)
    off = sphere_shell_offsets(1.0, 0.25, depth=0.5)
    q = _random_quats(rng, 1)[0]
    fj = rng.normal(size=off.shape)
    ref = force_torque(body_positions(R, q, off), fj, R, box, per)
    wrapped = np.mod(body_positions(R2, q, off), box)
    np.testing.assert_allclose(force_torque(wrapped, fj, R2, box, per), ref, atol=1e-12)
