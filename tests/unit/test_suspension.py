"""Spheres under Lees-Edwards shear: sheared minimum images, pair search, the lubrication pair update with an
image velocity, wrapping, random placement and the repulsion's virial.

References: brute-force searches over the explicit images (an image k boxes up z sits k offset further along
x and moves k rate L_z faster along x, `decomposition.LeesEdwards`); the unsheared pair update applied to the
partner's image velocity; momentum conservation; the pair sum r_ij F_ij of the repulsion forces.
"""

import itertools

import numpy as np
import pytest

from sphve.bodies.rigid import surface_velocity
from sphve.bodies.spheres import initial_motion
from sphve.core.geometry import minimum_image, wrap_periodic
from sphve.core.geometry import nearest_image as nb_minimum_image
from sphve.physics.shortrange import (
    Bodies,
    Pairs,
    Planes,
    ShortRangeCoef,
    close_pairs,
    pair_update,
    repulsion_forces,
    repulsion_virial,
)
from sphve.scene import SceneError, load_scene, placement
from sphve.scene.placement import random_centres, relaxed_centres, sphere_count

L = np.array([3.0, 2.0, 2.5])
PER = np.array([True, True, True])
OFFSET = 1.1  # x offset of the images one box up z


def _brute_image(d):
    """The nearest of the explicit images c_i - (c_j + k (L_z e_z + offset e_x) + m L_x e_x + n L_y e_y)."""
    best = None
    for k, m, n in itertools.product(range(-2, 3), repeat=3):
        e = d - np.array([k * OFFSET + m * L[0], n * L[1], k * L[2]])
        if best is None or e @ e < best[0] @ best[0]:
            best = (e, k)
    return best


def test_sheared_minimum_image_is_the_nearest_explicit_image():
    rng = np.random.default_rng(3)
    d = (rng.random((200, 3)) - 0.5) * 2 * L
    got, k = minimum_image(d, L, PER, OFFSET, counts=True)
    for row, kk, dd in zip(got, k, d, strict=True):
        want, wk = _brute_image(dd)
        # z is wrapped first (nearest in z), then x and y: the nearest image whenever |d_z| < L_z / 2 decides
        assert abs(row[2]) <= 0.5 * L[2] + 1e-12
        if np.linalg.norm(want) < 0.5 * L[2]:  # close partners, those the physics asks for: the same image
            np.testing.assert_allclose(row, want, atol=1e-12)
            assert kk == wk
        nb, nk = nb_minimum_image(dd, L, PER, OFFSET)
        np.testing.assert_allclose(nb, row, atol=1e-13)
        assert nk == kk


def test_surface_velocity_of_a_sheared_image():
    """A point near z = 0 of a sphere centred near the top: its centre image one box down (x - offset) moves
    one jump slower along x."""
    jump = 0.7
    R = np.array([[1.0, 1.0, 2.45]])
    p = np.array([[1.0 - OFFSET + 3.0, 1.0, 0.05]])  # R's image one box down, then wrapped in x, plus 0.1 z
    u = surface_velocity(np.array([[0.2, 0.0, 0.0]]), np.array([[0.0, 0.0, 0.0]]), R, p, L, PER, OFFSET, jump)
    np.testing.assert_allclose(u, [[0.2 - jump, 0.0, 0.0]], atol=1e-14)


def test_close_pairs_with_an_offset_match_all_pairs():
    rng = np.random.default_rng(7)
    Lb = np.array([12.0, 9.0, 10.0])
    n = 300
    centre = rng.random((n, 3)) * Lb
    radius = rng.uniform(0.2, 0.5, n)
    reach = 0.4
    for offset in (0.0, 3.7, 11.9):
        pi, pj = close_pairs(centre, radius, Lb, PER, offset, reach)
        want = []
        for i in range(n):
            for j in range(i + 1, n):
                d, _ = nb_minimum_image(centre[i] - centre[j], Lb, PER, offset)
                if np.linalg.norm(d) - radius[i] - radius[j] < reach:
                    want.append((i, j))
        assert list(zip(pi.tolist(), pj.tolist(), strict=True)) == want and len(want) > 10


def test_pair_update_with_an_image_velocity():
    """Reference: the unsheared update of i against j's image (V_j + dv e_x), then shifted back."""
    rng = np.random.default_rng(1)
    V = rng.normal(size=(2, 3))
    m = np.array([2.0, 5.0])
    e = np.array([0.6, 0.0, 0.8])
    dv = 1.3
    ref = V.copy()
    ref[1, 0] += dv
    pair_update(ref, 0, 1, e, -30.0, -4.0, m[0], m[1], True, 0.1, 0.0)
    ref[1, 0] -= dv
    p0 = m @ V
    pair_update(V, 0, 1, e, -30.0, -4.0, m[0], m[1], True, 0.1, dv)
    np.testing.assert_allclose(V, ref, atol=1e-14)
    np.testing.assert_allclose(m @ V, p0, atol=1e-14)
    W = np.array([[0.5, 0.1, 0.0], [0.2, 0.0, 0.0]])  # j fixed: i relaxes towards the image's velocity
    pair_update(W, 0, 1, np.array([1.0, 0.0, 0.0]), -1e9, -1e9, 1.0, np.inf, False, 1.0, dv)
    np.testing.assert_allclose(W[0], [0.2 + dv, 0.0, 0.0], atol=1e-8)


def test_wrap_across_the_shear_boundary_shifts_x_and_the_velocity():
    lo = np.zeros(3)
    pos = np.array([[0.5, 0.5, 2.6], [0.5, 0.5, -0.1], [0.5, 0.5, 1.0]])
    vel = np.zeros((3, 3))
    out = wrap_periodic(pos, PER, lo, L, OFFSET, vel, 0.7)
    want = [[0.5 - OFFSET + 3.0, 0.5, 0.1], [0.5 + OFFSET, 0.5, 2.4], [0.5, 0.5, 1.0]]
    np.testing.assert_allclose(out, want, atol=1e-14)
    np.testing.assert_allclose(vel[:, 0], [-0.7, 0.7, 0.0])


def test_random_placement_is_seeded_and_clear():
    size = (1.0, 1.0, 1.0)
    n = sphere_count(0.25, 0.08, size)
    assert n == round(0.25 / (4 / 3 * np.pi * 0.08**3))
    a = random_centres(n, 0.08, size, (True, True, True), 5, 0.1)
    b = random_centres(n, 0.08, size, (True, True, True), 5, 0.1)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, random_centres(n, 0.08, size, (True, True, True), 6, 0.1))
    d = a[:, None, :] - a[None, :, :]
    d -= np.round(d)  # unit box: minimum image
    r = np.sqrt((d**2).sum(-1)) + 10 * np.eye(n)
    assert r.min() >= 0.08 * 2.1 - 1e-12
    walled = random_centres(20, 0.08, size, (True, True, False), 1, 0.1)
    assert walled[:, 2].min() >= 0.088 and walled[:, 2].max() <= 1 - 0.088


def _min_gap(c, radius, size, per, fixed=()):
    """The smallest surface gap (in radii) among the centres c and to the fixed (centre, radius) spheres."""
    d = minimum_image((c[:, None, :] - c[None, :, :]).reshape(-1, 3), size, per).reshape(len(c), len(c), 3)
    r = np.sqrt((d**2).sum(-1)) + 10 * np.eye(len(c))
    gaps = [(r.min() - 2 * radius) / radius]
    for centre, rad in fixed:
        f = minimum_image(c - np.asarray(centre), size, per)
        gaps.append((np.sqrt((f**2).sum(-1)).min() - radius - rad) / radius)
    return min(gaps)


def test_relaxed_placement_reaches_the_dense_end(monkeypatch):
    # Reference: the definition of the placement (every surface gap >= min_gap radii, minimum image, centres
    # inside the walls), at phi = 0.45, beyond the random-sequential-addition jamming (~0.38) where
    # random_centres gives up; deterministic for a seed.
    size, radius, per = (1.0, 1.0, 1.0), 0.1, (True, True, True)
    n = sphere_count(0.45, radius, size)
    monkeypatch.setattr(placement, "ATTEMPTS_PER_SPHERE", 2000)  # it jams either way; 1e5 draws take 25 s
    with pytest.raises(RuntimeError, match="no room"):
        random_centres(n, radius, size, per, 3, 0.05)
    a = relaxed_centres(n, radius, size, per, 3, 0.05)
    np.testing.assert_array_equal(a, relaxed_centres(n, radius, size, per, 3, 0.05))
    assert a.shape == (n, 3) and _min_gap(a, radius, size, np.array(per)) >= 0.05 - 1e-12
    assert a.min() >= 0 and a.max() < 1
    fixed = [((0.5, 0.5, 0.5), 0.15)]
    walled = relaxed_centres(40, radius, size, (True, True, False), 1, 0.1, fixed)
    assert _min_gap(walled, radius, size, np.array([True, True, False]), fixed) >= 0.1 - 1e-12
    assert walled[:, 2].min() >= 0.11 - 1e-12 and walled[:, 2].max() <= 0.89 + 1e-12


def test_suspension_scene_places_its_spheres():
    sc = load_scene("suspension-rheology")
    assert sc.suspension.phi == 0.1 and len(sc.spheres) == 12
    phi = len(sc.spheres) * sc.spheres[0].volume / 0.5**3
    assert abs(phi - 0.1) < 0.5 * sc.spheres[0].volume / 0.5**3  # the nearest count
    with pytest.raises(SceneError, match="suspension.phi = 0.45: no room"):
        load_scene("suspension-rheology", ["suspension.phi=0.45", "suspension.min_gap=0.5"])
    dense = load_scene("suspension-rheology", ["suspension.phi=0.45", "suspension.placement='relaxed'"])
    assert len(dense.spheres) == sphere_count(0.45, dense.spheres[0].radius, (0.5, 0.5, 0.5))
    with pytest.raises(SceneError, match="suspension.placement"):
        load_scene("suspension-rheology", ["suspension.placement='lattice'"])


def test_free_spheres_start_on_the_affine_motion():
    sc = load_scene("suspension-rheology")
    s = sc.spheres[0]
    v, om = initial_motion(sc, s)
    np.testing.assert_allclose(v, [1.0 * (s.centre[2] - 0.25), 0.0, 0.0])
    np.testing.assert_allclose(om, [0.0, 0.5, 0.0])
    rest = load_scene("suspension-rheology", ["shear.start='rest'"])
    np.testing.assert_allclose(initial_motion(rest, rest.spheres[0])[0], 0.0)


def test_repulsion_virial_is_the_pair_sum():
    k = ShortRangeCoef(eta=1.0, cut_n=0.0, cut_t=0.0, s_min=1e-5, lub_walls=False, rep_force=2.0, tau=50.0,
                       rep_cut=5.0, rep_s_min=1e-6, rep_walls=False)
    # radius 0.5 each, across the z boundary: j's image one box down (k = -1) sits at x - offset, gap 0.02
    centre = np.array([[0.5, 1.0, 0.5], [0.53 + OFFSET, 1.0, 1.98]])
    radius = np.array([0.5, 0.5])
    bodies = Bodies(centre, radius, L, PER, OFFSET, 0.7)
    pairs = Pairs(np.array([0]), np.array([1]), np.zeros(0, np.int64), np.zeros(0, np.int64))
    f = np.zeros((2, 3))
    gap = repulsion_forces(bodies, pairs, Planes(np.zeros((0, 3)), np.zeros((0, 3))), k, f)
    assert 0 < gap < 0.1 and np.abs(f).max() > 0
    W = np.zeros((3, 3))
    repulsion_virial(bodies, pairs, k, W)
    d, up = nb_minimum_image(centre[0] - centre[1], L, PER, OFFSET)
    assert up == -1
    np.testing.assert_allclose(W, np.outer(d, f[0]), rtol=1e-12)
