"""Lubrication with rotation (issue 29, `sphve.physics.spin_lubrication`). References: the near-contact
logarithmic coefficients of Jeffrey & Onishi (1984) as tabulated by Kim & Karrila (1991, Table 11.x):
Y^A_11 = 4 l(2 + l + 2 l^2) / (15 (1 + l)^3), Y^B_11 = l(4 + l) / (5 (1 + l)^2) (magnitude),
Y^C_11 = 2 l / (5 (1 + l)), Y^C_12 = l^2 / (10 (1 + l)) for radius ratio l = b/a (normalised by 6 pi eta a,
4 pi eta a^2, 8 pi eta a^3); at a wall Goldman, Cox & Brenner's 8/15, 1/10, 2/15, 2/5 (F*_t, T*_t, F*_r,
T*_r). The resistance is read off the kernel at a tiny h (its forces are -M dY/h), and its exactness as
backward Euler is checked against a dense solve."""

import math

import numpy as np
import pytest

from sphve.physics.shortrange import pair_update
from sphve.physics.spin_lubrication import lubrication_solve_spin, pair_arms, spin_update


def _g_pair(a, b):
    """The translational tangential resistance at eta = 1, L = 1 (shortrange.lubrication_sphere's ct)."""
    return -6 * math.pi * 4 * a * b * (2 * a * a + a * b + 2 * b * b) / (15 * (a + b) ** 3)


def _resistance(a, b, e, gap=0.0, wall=False, h=1e-9):
    """The 12 x 12 tangential+normal resistance R (F = -R Y, Y = (U_a, U_b, Omega_a, Omega_b)) that
    `spin_update` integrates, probed column by column at unit masses and inertias; f = 0."""
    if wall:
        geom, g, inv = (a, 0.0, -0.5, a), -6 * math.pi * a * 8 / 15, (1.0, 0.0, 1.0, 0.0)
    else:
        arms = pair_arms(np.array([a, b]), np.array([0]), np.array([1]), np.array([gap]))[0]
        geom, g, inv = tuple(arms), _g_pair(a, b), (1.0, 1.0, 1.0, 1.0)
    R = np.zeros((12, 12))
    out = np.empty((4, 3))
    for col in range(12):
        Y = np.zeros(12)
        Y[col] = 1.0
        V, W = Y[:6].reshape(2, 3).copy(), Y[6:].reshape(2, 3).copy()
        spin_update(V, W, 0, -1 if wall else 1, e, (0.0, g), inv, geom, h, np.zeros(3), out)
        R[:, col] = -out.reshape(12) / h
    return R


def test_pair_resistance_has_jeffrey_onishi_log_terms_for_any_radius_ratio():
    e = np.array([0.0, 0.0, 1.0])  # from b to a
    for a, b in ((1.0, 1.0), (1.0, 2.5), (2.0, 0.7)):
        lam = b / a
        R = _resistance(a, b, e)
        assert np.allclose(R, R.T, atol=1e-6 * np.abs(R).max())  # reciprocal
        assert np.linalg.eigvalsh(0.5 * (R + R.T)).min() > -1e-6 * np.abs(R).max()  # dissipative
        ya11 = 4 * lam * (2 + lam + 2 * lam**2) / (15 * (1 + lam) ** 3)
        yb11 = lam * (4 + lam) / (5 * (1 + lam) ** 2)
        yc11 = 2 * lam / (5 * (1 + lam))
        yc12 = lam**2 / (10 * (1 + lam))
        # a translating along x: force -6 pi a Y^A_11 on a, torque about y (e x U) of 4 pi a^2 Y^B_11
        assert -R[0, 0] == pytest.approx(-6 * math.pi * a * ya11, rel=1e-6)
        assert -R[3, 0] == pytest.approx(6 * math.pi * a * ya11, rel=1e-6)  # b gets the opposite force
        assert -R[7, 0] == pytest.approx(4 * math.pi * a * a * yb11, rel=1e-6)
        # a turning about y: torque -8 pi a^3 Y^C_11 on a; b turning about y: -8 pi a^3 Y^C_12 on a
        assert -R[7, 7] == pytest.approx(-8 * math.pi * a**3 * yc11, rel=1e-6)
        assert -R[7, 10] == pytest.approx(-8 * math.pi * a**3 * yc12, rel=1e-6)
        # nothing along e (f = 0) and nothing from spin about e
        assert np.allclose(R[:, [2, 5, 8, 11]], 0.0, atol=1e-6 * np.abs(R).max())


def test_wall_resistance_has_goldman_cox_brenner_log_terms():
    """Sphere above a wall (e = z), U along x, Omega about y: F*_t ~ -(8/15) L, T*_t ~ (1/10) L,
    F*_r ~ (2/15) L, T*_r ~ -(2/5) L (GCB's signs)."""
    a = 1.7
    R = _resistance(a, 0.0, np.array([0.0, 0.0, 1.0]), wall=True)
    assert -R[0, 0] / (6 * math.pi * a) == pytest.approx(-8 / 15, rel=1e-6)
    assert -R[7, 0] / (8 * math.pi * a * a) == pytest.approx(1 / 10, rel=1e-6)
    assert -R[0, 7] / (6 * math.pi * a * a) == pytest.approx(2 / 15, rel=1e-6)
    assert -R[7, 7] / (8 * math.pi * a**3) == pytest.approx(-2 / 5, rel=1e-6)


def test_spin_update_is_exact_backward_euler_and_keeps_momenta():
    rng = np.random.default_rng(3)
    a, b, gap = 1.0, 1.6, 0.05
    e = rng.normal(size=3)
    e /= np.linalg.norm(e)
    m = np.array([2.0, 5.0])
    inertia = 0.4 * m * np.array([a, b]) ** 2
    arms = tuple(pair_arms(np.array([a, b]), np.array([0]), np.array([1]), np.array([gap]))[0])
    f, g, h = -30.0, _g_pair(a, b), 0.3
    V, W = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    out = np.empty((4, 3))
    inv = (1 / m[0], 1 / m[1], 1 / inertia[0], 1 / inertia[1])
    spin_update(V, W, 0, 1, e, (f, g), inv, arms, h, np.zeros(3), out)
    # the dense problem: (M + h R) Y' = M Y, R probed at a tiny step
    R = np.zeros((12, 12))
    for col in range(12):
        Y = np.zeros(12)
        Y[col] = 1.0
        o = np.empty((4, 3))
        spin_update(Y[:6].reshape(2, 3).copy(), Y[6:].reshape(2, 3).copy(), 0, 1, e, (f, g), inv, arms,
                    1e-9, np.zeros(3), o)
        R[:, col] = -np.repeat([m[0], m[1], inertia[0], inertia[1]], 3) * o.reshape(12) / 1e-9
    M = np.diag(np.repeat([m[0], m[1], inertia[0], inertia[1]], 3))
    Y0 = np.concatenate([V.ravel(), W.ravel()])
    Y1 = np.linalg.solve(M + h * R, M @ Y0)
    assert np.allclose(Y0 + out.reshape(12), Y1, rtol=1e-6, atol=1e-6)
    dU, dW = out[:2], out[2:]
    assert np.allclose(m @ dU, 0.0, atol=1e-12)  # linear momentum
    r = (a + b + gap) * e  # x_a - x_b: angular momentum about the origin, x_b at 0
    ang = np.cross(r, m[0] * dU[0]) + inertia[0] * dW[0] + inertia[1] * dW[1]
    assert np.allclose(ang, 0.0, atol=1e-12)


def test_rigid_rotation_of_a_pair_is_not_resisted():
    a, b, gap = 1.0, 2.0, 0.1
    e = np.array([0.0, 0.0, 1.0])
    om = np.array([0.3, -0.7, 0.2])
    xa, xb = (a + b + gap) * e, np.zeros(3)
    V = np.array([np.cross(om, xa), np.cross(om, xb)]) + np.array([0.1, 0.2, 0.0])  # and a translation
    W = np.array([om, om])
    arms = tuple(pair_arms(np.array([a, b]), np.array([0]), np.array([1]), np.array([gap]))[0])
    out = np.empty((4, 3))
    spin_update(V, W, 0, 1, e, (-50.0, _g_pair(a, b)), (1.0, 1.0, 1.0, 1.0), arms, 1.0, np.zeros(3), out)
    assert np.allclose(out, 0.0, atol=1e-13)


def test_without_rotation_it_is_the_translational_update():
    """Zero spins and zero lever arms: `spin_update` gives `shortrange.pair_update`'s velocities."""
    rng = np.random.default_rng(5)
    a, b = 1.0, 1.4
    e = np.array([0.6, 0.0, 0.8])
    m = np.array([2.0, 5.0])
    V = rng.normal(size=(2, 3))
    ref = V.copy()
    pair_update(ref, 0, 1, e, -30.0, _g_pair(a, b), m[0], m[1], True, 0.1, 0.0)
    out = np.empty((4, 3))
    c = 0.5 * (a - b) / (a + b)
    spin_update(V, np.zeros((2, 3)), 0, 1, e, (-30.0, _g_pair(a, b)), (1 / m[0], 1 / m[1], 0.0, 0.0),
                (0.0, 0.0, c, a * b / (a + b)), 0.1, np.zeros(3), out)
    assert np.allclose(V + out[:2], ref, rtol=1e-12, atol=1e-12)


def test_sweeps_of_one_pair_and_one_wall_converge_to_the_joint_backward_euler():
    """Sphere 0 between a wall (below) and sphere 1 (above): the Gauss-Seidel sweeps reach the solution of
    the joint implicit problem, which is independent of the sweep order; momentum leaves only by the wall."""
    rng = np.random.default_rng(7)
    radius = np.array([1.0, 1.3])
    mass = np.array([3.0, 4.0])
    inertia = 0.4 * mass * radius**2
    e = np.array([[0.0, 0.0, 1.0]])  # from 0 to 1 (pair (1, 0) stored as i = 1, j = 0)
    pi, pj, gap = np.array([1]), np.array([0]), np.array([0.05])
    arms = pair_arms(radius, pi, pj, gap)
    g = np.array([_g_pair(radius[1], radius[0])])
    geo = (pi, pj, e, np.array([-20.0]), g, np.zeros(1), np.array([0]), np.array([[0.0, 0.0, 1.0]]),
           np.array([-40.0]), np.array([-6 * math.pi * 8 / 15]), np.array([[0.05, 0.0, 0.0]]))
    V0, W0 = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    h = 0.2
    V, W = V0.copy(), W0.copy()
    J = (np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3)))
    n = lubrication_solve_spin(V, W, geo, arms, (mass, inertia, radius), np.ones(2, np.bool_),
                               (h, 1e-13, 10000), J)
    assert 2 < n < 10000
    # the joint problem from the probed resistances of the two contacts
    dof = np.repeat([mass[0], mass[1], inertia[0], inertia[1]], 3)

    def forces(V, W):
        """-R Y of both contacts, from spin_update at a tiny h (the wall moving at 0.05 x)."""
        o = np.empty((4, 3))
        F = np.zeros(12)
        spin_update(V.copy(), W.copy(), 1, 0, e[0], (-20.0, g[0]), (1 / mass[1], 1 / mass[0],
                    1 / inertia[1], 1 / inertia[0]), tuple(arms[0]), 1e-9, np.zeros(3), o)
        F += np.concatenate([o[1], o[0], o[3], o[2]]) * dof / 1e-9
        spin_update(V.copy(), W.copy(), 0, -1, np.array([0.0, 0.0, 1.0]), (-40.0, -6 * math.pi * 8 / 15),
                    (1 / mass[0], 0.0, 1 / inertia[0], 0.0), (1.0, 0.0, -0.5, 1.0), 1e-9,
                    np.array([0.05, 0.0, 0.0]), o)
        F += np.concatenate([o[0], np.zeros(3), o[2], np.zeros(3)]) * dof / 1e-9
        return F

    zero = forces(np.zeros((2, 3)), np.zeros((2, 3)))  # the wall's motion drives
    R = np.zeros((12, 12))
    for col in range(12):
        Y = np.zeros(12)
        Y[col] = 1.0
        R[:, col] = -(forces(Y[:6].reshape(2, 3), Y[6:].reshape(2, 3)) - zero)
    Y0 = np.concatenate([V0.ravel(), W0.ravel()])
    Y1 = np.linalg.solve(np.diag(dof) + h * R, dof * Y0 + h * zero)
    assert np.allclose(np.concatenate([V.ravel(), W.ravel()]), Y1, rtol=1e-6, atol=1e-6)
    # the pair's impulses: equal and opposite on the spheres (J on i = 1)
    assert np.allclose(J[0][0], mass[1] * (V[1] - V0[1]), atol=1e-9)


def _wall_split(torques):
    """A free sphere sliding along +x at 0.05 a above a lubricated floor: its short-range term's split over
    0.01, from a real Simulation (the wiring of ``lubrication.torques``)."""
    from mpi4py import MPI

    from sphve.core.simulation import Simulation
    from sphve.scene import load_scene
    from sphve.terms import ShortRange

    d = {"domain": {"size": [4.0, 4.0, 4.0], "dx": 0.25}, "fluid": {"eta": 1.0, "c_s": 10.0},
         "time": {"t_end": 1.0}, "walls": {"normal": "z"},
         "lubrication": {"walls": True, "form": "shifted", "torques": torques},
         "spheres": [{"centre": [2.0, 2.0, 1.05], "radius": 1.0, "velocity": [0.1, 0.0, 0.0]}]}
    sim = Simulation(load_scene(d), MPI.COMM_SELF)
    term = next(t for t in sim.terms if isinstance(t, ShortRange))
    s = sim.spheres
    v0, w0 = s.velocity.copy(), s.omega.copy()
    term.split(sim, 0.01)
    return s, v0, w0, term.k


def test_torques_option_turns_a_sliding_sphere_near_a_wall():
    """With torques the wall's tangential lubrication spins the sliding sphere forward (about +y, GCB's
    T*_t > 0) and the velocity change is the 2 x 2 mode solve of `spin_update`; without, no spin and the
    translation law alone."""
    s, v0, w0, k = _wall_split(True)
    assert s.omega[0, 1] > 0.0 and abs(s.omega[0, 0]) < 1e-15 and abs(s.omega[0, 2]) < 1e-15
    from sphve.physics.shortrange import lubrication_wall

    f, g = lubrication_wall(0.05, 1.0, k)
    V, W, out = v0.copy(), w0.copy(), np.empty((4, 3))
    spin_update(V, W, 0, -1, np.array([0.0, 0.0, 1.0]), (f, g), (1 / s.mass[0], 0.0, 1 / s.inertia[0], 0.0),
                (1.0, 0.0, -0.5, 1.0), 0.01, np.zeros(3), out)
    assert np.allclose(s.velocity[0], v0[0] + out[0], rtol=1e-9) and np.allclose(s.omega[0], w0[0] + out[2])
    s_off, v0, w0, _ = _wall_split(False)
    assert np.all(s_off.omega == w0)
    assert s_off.velocity[0, 0] == pytest.approx(v0[0, 0] / (1 - g * 0.01 / s.mass[0]), rel=1e-12)


def test_mode_forces_are_the_rates_of_the_update():
    """`mode_forces` (the diagnostic form) equals -M dY/h of `spin_update` at a tiny h, for a pair."""
    rng = np.random.default_rng(11)
    a, b = 1.0, 0.6
    e = np.array([0.0, 0.6, 0.8])
    arms = tuple(pair_arms(np.array([a, b]), np.array([0]), np.array([1]), np.array([0.02]))[0])
    V, W = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    out = np.empty((4, 3))
    spin_update(V.copy(), W.copy(), 0, 1, e, (0.0, _g_pair(a, b)), (1.0, 1.0, 1.0, 1.0), arms, 1e-9,
                np.zeros(3), out)
    from sphve.physics.spin_lubrication import mode_forces

    fa, ta, tb = mode_forces(_g_pair(a, b), arms, V[0] - V[1], W[0], W[1], e)
    assert np.allclose(out[0] / 1e-9, fa, rtol=1e-6) and np.allclose(out[2] / 1e-9, ta, rtol=1e-6)
    assert np.allclose(out[3] / 1e-9, tb, rtol=1e-6)


def test_wall_slide_roll_has_the_gcb_log_terms_of_sliding_and_rolling():
    """`wall_slide_roll` at L = 1: sliding F* = 8/15, T* = 1/10 (GCB's F*_t, T*_t log coefficients); rolling
    (Omega = U/a) F* = 8/15 - 2/15 = 2/5, T* = 1/10 - 2/5 = -3/10; without torques 8/15 and 0 for both."""
    from sphve.physics.spin_lubrication import wall_slide_roll

    g = -6 * math.pi * 8 / 15
    assert wall_slide_roll(g, 0.0, 1.0) == pytest.approx((8 / 15, 1 / 10), rel=1e-12)
    assert wall_slide_roll(g, 1.0, 1.0) == pytest.approx((2 / 5, -3 / 10), rel=1e-12)
    assert wall_slide_roll(g, 1.0, 1.0, torques=False) == pytest.approx((8 / 15, 0.0))
