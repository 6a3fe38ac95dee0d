"""Short-range kernels (issue 13): lubrication functions, the pairwise backward-Euler update, repulsion,
the close-pair search. References: physics.md 4.1-4.6 and 5 (formulas written out here independently)."""

import math

import numpy as np
import pytest

from sphve.physics.shortrange import (
    ShortRangeCoef,
    close_pairs,
    lubrication_solve,
    lubrication_sphere,
    lubrication_wall,
    pair_update,
    repulsion,
)

K = ShortRangeCoef(eta=2.0, cut_n=0.4, cut_t=0.1, s_min=1e-5, lub_walls=True, rep_force=2.0, tau=50.0,
                   rep_cut=5.0, rep_s_min=1e-6, rep_walls=True)


def test_equal_sphere_lubrication_is_the_shifted_leading_terms():
    a, s = 1.0, 0.05
    f, g = lubrication_sphere(s, a, a, K)
    f_ref = -6 * math.pi * 2.0 * (a * a / 4 * (1 / s - 1 / 0.4) + 9 * a / 40 * math.log(0.4 / s))
    g_ref = -6 * math.pi * 2.0 * a / 6 * math.log(0.1 / s)
    assert f == pytest.approx(f_ref, rel=1e-13) and g == pytest.approx(g_ref, rel=1e-13)
    assert lubrication_sphere(0.4, a, a, K) == (0.0, 0.0)  # zero at and beyond the cut-offs
    assert lubrication_sphere(0.2, a, a, K)[1] == 0.0
    assert lubrication_sphere(0.4 - 1e-9, a, a, K)[0] == pytest.approx(0.0, abs=1e-6)  # continuous
    assert lubrication_sphere(0.0, a, a, K) == lubrication_sphere(1e-5, a, a, K)  # clipped at s_min a


def test_unequal_sphere_lubrication_general_radii():
    a, b, s = 1.0, 2.5, 0.02
    f, g = lubrication_sphere(s, a, b, K)
    lam = b / a
    xi_lead = (a * b / (a + b)) ** 2
    g2 = lam * (1 + 7 * lam + lam**2) / (5 * (1 + lam) ** 3) * a  # X11A log coefficient, times a
    g2t = 4 * lam * (2 + lam + 2 * lam**2) / (15 * (1 + lam) ** 3) * a
    f_ref = -12 * math.pi * (xi_lead * (1 / s - 1 / 0.4) + g2 * math.log(0.4 / s))
    assert f == pytest.approx(f_ref, rel=1e-12)
    assert g == pytest.approx(-12 * math.pi * g2t * math.log(0.1 / s), rel=1e-12)


def test_wall_lubrication_is_brenner_near_contact_shifted():
    a, s = 1.0, 0.01
    f, g = lubrication_wall(s, a, K)
    assert f == pytest.approx(-12 * math.pi * (1 / s - 1 / 0.4 + 0.2 * math.log(0.4 / s)), rel=1e-12)
    assert g == pytest.approx(-12 * math.pi * 8 / 15 * math.log(0.1 / s), rel=1e-12)


def test_pair_update_is_backward_euler_and_conserves_momentum():
    rng = np.random.default_rng(1)
    V = rng.normal(size=(2, 3))
    m = np.array([2.0, 5.0])
    e = np.array([0.6, 0.0, 0.8])
    f, g, h = -30.0, -4.0, 0.1
    p0 = m @ V
    u = V[0] - V[1]
    pair_update(V, 0, 1, e, f, g, m[0], m[1], True, h, 0.0)
    mu = 1 / m[0] + 1 / m[1]
    un, ut = np.dot(u, e) * e, u - np.dot(u, e) * e
    u_new = un / (1 - f * mu * h) + ut / (1 - g * mu * h)
    assert np.allclose(V[0] - V[1], u_new, rtol=1e-14, atol=1e-15)
    assert np.allclose(m @ V, p0, rtol=0, atol=1e-14)


def test_fixed_partner_keeps_its_velocity():
    V = np.array([[1.0, 0.5, 0.0], [0.2, 0.0, 0.0]])
    pair_update(V, 0, 1, np.array([1.0, 0.0, 0.0]), -10.0, -1.0, 1.0, np.inf, False, 0.1, 0.0)
    assert np.allclose(V[1], [0.2, 0.0, 0.0])
    assert V[0, 0] == pytest.approx(0.2 + 0.8 / 2.0) and V[0, 1] == pytest.approx(0.5 / 1.1)


def _cluster():
    """Three free spheres in a row, both pairs lubricated (stiff: f mu h ~ 40)."""
    V = np.array([[1.0, 0.0, 0.0], [0.0, 0.3, 0.0], [-1.0, 0.0, 0.2]])
    mass = np.array([1.0, 2.0, 3.0])
    e = np.array([[-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    geo = (np.array([0, 1]), np.array([1, 2]), e, np.array([-50.0, -20.0]), np.array([-5.0, -2.0]),
           np.zeros(2), np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0), np.zeros(0), np.zeros((0, 3)))
    return V, mass, geo


@pytest.mark.parametrize("max_sweeps", [1, 2, 7])
def test_sweeps_conserve_the_momentum_of_a_cluster(max_sweeps):
    """Any number of sweeps keeps the total momentum (each pair's update does)."""
    V, mass, geo = _cluster()
    p0 = mass @ V
    lubrication_solve(V, geo, mass, np.ones(3, np.bool_), 0.5, 0.0, max_sweeps, np.zeros((2, 3)))
    assert np.allclose(mass @ V, p0, atol=1e-14)


def test_sweeps_converge_to_the_global_backward_euler_step():
    """Reference: the dense solve of m_i v_i' = m_i v_i + h sum_pairs R_p (v_a' - v_b'), R = f ee + g (1 - ee)
    (backward Euler of every pair at once); the Gauss-Seidel sweeps reach it to 1e-10."""
    V, mass, geo = _cluster()
    pi, pj, e, f, g = geo[:5]
    h = 0.5
    A = np.kron(np.diag(mass), np.eye(3))
    for t in range(2):
        R = f[t] * np.outer(e[t], e[t]) + g[t] * (np.eye(3) - np.outer(e[t], e[t]))
        for a, b in ((pi[t], pj[t]), (pj[t], pi[t])):
            A[3 * a:3 * a + 3, 3 * a:3 * a + 3] -= h * R
            A[3 * a:3 * a + 3, 3 * b:3 * b + 3] += h * R
    want = np.linalg.solve(A, (mass[:, None] * V).ravel()).reshape(3, 3)
    n = lubrication_solve(V, geo, mass, np.ones(3, np.bool_), h, 1e-13, 100000, np.zeros((2, 3)))
    assert np.allclose(V, want, rtol=0, atol=1e-10), (n, V - want)


def test_one_pair_is_exact_after_one_sweep():
    """With one pair the first sweep is the exact pair update; the second only confirms it."""
    V, mass, geo = _cluster()
    geo = tuple(x[:1] if k < 6 else x for k, x in enumerate(geo))
    W = V.copy()
    pair_update(W, 0, 1, geo[2][0], geo[3][0], geo[4][0], mass[0], mass[1], True, 0.5, 0.0)
    assert lubrication_solve(V, geo, mass, np.ones(3, np.bool_), 0.5, 1e-12, 100, np.zeros((1, 3))) == 2
    assert np.allclose(V, W, rtol=0, atol=1e-15)


def test_repulsion_is_eq9_shifted_and_cut():
    s = 0.01
    e, e5 = math.exp(-50 * s), math.exp(-5)
    assert repulsion(s, 1.0, K) == pytest.approx(2.0 * 50 * (e / (1 - e) - e5 / (1 - e5)), rel=1e-13)
    assert repulsion(5 / 50, 1.0, K) == 0.0 and repulsion(1.0, 1.0, K) == 0.0
    assert repulsion(5 / 50 - 1e-12, 1.0, K) == pytest.approx(0.0, abs=1e-8)
    assert repulsion(-1.0, 1.0, K) == repulsion(1e-6, 1.0, K)  # clipped at s_min a: finite on overlap


@pytest.mark.parametrize("periodic", [(True, True, True), (True, False, True)])
def test_close_pairs_match_all_pairs(periodic):
    rng = np.random.default_rng(7)
    L = np.array([12.0, 9.0, 10.0])
    n = 300
    centre = rng.random((n, 3)) * L
    radius = rng.uniform(0.2, 0.5, n)
    reach = 0.4
    pi, pj = close_pairs(centre, radius, L, np.array(periodic), 0.0, reach)
    want = []
    for i in range(n):
        for j in range(i + 1, n):
            d = centre[i] - centre[j]
            d -= np.where(periodic, L * np.round(d / L), 0.0)
            if np.linalg.norm(d) - radius[i] - radius[j] < reach:
                want.append((i, j))
    assert list(zip(pi.tolist(), pj.tolist(), strict=True)) == want and len(want) > 10


def test_approach_limit_halves_the_room_and_keeps_momentum():
    """A pair closing faster than half its distance to s_stop = 0.5 s_min per dt is slowed to exactly that,
    with the total momentum kept; a separating pair and a slow one are left alone."""
    from sphve.physics.shortrange import STOP_FRACTION, approach_limit

    mass = np.array([1.0, 3.0, 2.0, 2.0])
    radius = np.ones(4)
    V = np.array([[-1.0, 0.2, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    e = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])  # from j to i: u_n = (V_i - V_j) . e
    gap = np.array([1e-4, 1e-4])
    geo = (np.array([0, 2]), np.array([1, 3]), e, np.zeros(2), np.zeros(2), np.zeros(2),
           np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0), np.zeros(0), np.zeros((0, 3)))
    p0 = mass @ V
    dt = 0.01
    n = approach_limit(V, geo, gap, np.zeros(0), mass, np.ones(4, np.bool_), K, radius, dt)
    assert n == 1
    stop = STOP_FRACTION * K.s_min
    assert (V[0, 0] - V[1, 0]) * dt == pytest.approx(-0.5 * (1e-4 - stop), rel=1e-12)
    assert V[0, 1] == 0.2 and np.allclose(V[2:], [[1.0, 0, 0], [-1.0, 0, 0]])  # separating: untouched
    assert np.allclose(mass @ V, p0, rtol=0, atol=1e-15)


def test_pair_le_return_error_follows_x_past_half_the_box():
    """The reversal test's X is followed continuously: a pair ending 1.17 a past its start at X0 = 10 a in a
    20 a box (imaged to -8.83 a, the a/dx 3 run's end) is 11.17 a away, not -8.83 a (its error 1.17 a, not
    18.8 a); ordinary steps are unchanged."""
    from sphve.validation.shortrange_cases import unwrapped

    assert unwrapped(9.9, 9.9, 9.95, 20.0) == pytest.approx(9.95)
    assert unwrapped(9.99, 9.99, -9.98, 20.0) == pytest.approx(10.02)
    x, raw = 9.0, 9.0
    for new in (9.5, 9.99, -9.6, -9.2, -8.83):
        x, raw = unwrapped(x, raw, new, 20.0), new
    assert x == pytest.approx(11.17)


def test_reversal_return_offsets_at_equal_x():
    """`return_offsets` compares the way back with the way in at equal X: a synthetic path that comes in on
    Z = -0.8 from X = 10 to 0 and goes back on Z = -0.8 - 0.01 X past half the 20 a box (imaged to negative
    X) reads -0.01 x at each x; a path that retraces itself reads 0 everywhere (the Stokes reference)."""
    from sphve.validation.shortrange_cases import return_offsets

    xin = np.linspace(10.0, 0.05, 200)
    xback = np.linspace(0.05, 11.0, 220)
    t = np.arange(420, dtype=float)
    X = np.concatenate([xin, np.where(xback > 10.0, xback - 20.0, xback)])
    Z = np.concatenate([np.full(200, -0.8), -0.8 - 0.01 * xback])
    out = return_offsets(np.column_stack([t, X, Z]), 199.5, 20.0)
    assert set(out) == {9.5, 8.0, 6.0, 4.0, 3.0, 2.0, 1.5, 1.0, 0.5}
    for x, dz in out.items():
        assert dz == pytest.approx(-0.01 * x, abs=1e-12)
    same = np.column_stack([t[:400], np.concatenate([xin, xin[::-1]]), np.full(400, -0.8)])
    assert all(abs(v) < 1e-15 for v in return_offsets(same, 199.5, 20.0).values())
