"""Tests of sphve.validation.analytic against independent references: finite differences, limits, RK4."""

import math

import numpy as np
import pytest

from sphve.validation import analytic
from sphve.validation.analytic import (
    couette_startup,
    couette_startup_symmetric,
    homogeneous_shear_conformation,
    poiseuille_startup,
    steady_poiseuille,
)

T_CHECK = (0.2, 1.0, 2.0, 6.0)
NCELL = 400


def _fd_channel(beta_s, lam, t_out, *, g=0.0, u_top=0.0, ncell=NCELL, steps_per_lam=1000):
    """Solve u_t = g + eta_s u_yy + tau_y, tau + lam tau_t = eta_p u_y (L = rho = eta_0 = 1) by FD.

    Second-order staggered grid (u on nodes, tau on mid-cells) with Crank-Nicolson in time, started by four
    backward-Euler half steps (Rannacher) to damp the impulsive start; returns the node positions, the
    profiles at the times t_out (multiples of the step) and the centre-line history.
    """
    eta_s, eta_p = beta_s, 1.0 - beta_s
    h, dt = 1.0 / ncell, lam / steps_per_lam
    y = np.linspace(0.0, 1.0, ncell + 1)
    m = ncell - 1
    lap = (np.diag(-2.0 * np.ones(m)) + np.diag(np.ones(m - 1), 1) + np.diag(np.ones(m - 1), -1)) / h**2
    bc = np.zeros(m)
    bc[-1] = u_top / h**2  # Dirichlet wall values in the Laplacian of u^{n+1}

    u = np.zeros(ncell + 1)
    u[-1] = u_top
    tau = np.zeros(ncell)

    def grad(v):
        return np.diff(v) / h

    # Backward Euler (step k): tau' = p tau + q D u' and (I - k kap L) u' = u + k kap b + k g + k p G tau.
    k = 0.5 * dt
    p_be, q_be = 1.0 / (1.0 + k / lam), k * eta_p / (lam + k)
    kap_be = eta_s + q_be
    inv_be = np.linalg.inv(np.eye(m) - k * kap_be * lap)
    for _ in range(4):
        u[1:-1] = inv_be @ (u[1:-1] + k * kap_be * bc + k * g + k * p_be * grad(tau))
        tau = p_be * tau + q_be * grad(u)
    # Crank-Nicolson: tau' = p tau + q D(u' + u), the momentum equation then closes on u' alone.
    r = dt / (2.0 * lam)
    p_cn, q_cn = (1.0 - r) / (1.0 + r), r * eta_p / (1.0 + r)
    kap = eta_s + q_cn
    inv_cn = np.linalg.inv(np.eye(m) - 0.5 * dt * kap * lap)
    n_total = round(max(t_out) / dt)
    wanted = {round(t / dt): t for t in t_out}
    profiles, centre = {}, np.zeros(n_total + 1)
    centre[2] = u[ncell // 2]  # the Euler start has reached t = 2 dt
    for n in range(3, n_total + 1):  # step n ends at t = n dt
        lap_u = (u[2:] - 2.0 * u[1:-1] + u[:-2]) / h**2
        rhs = u[1:-1] + 0.5 * dt * kap * (lap_u + bc) + dt * g + 0.5 * dt * (1.0 + p_cn) * grad(tau)
        u_old = u.copy()
        u[1:-1] = inv_cn @ rhs
        tau = p_cn * tau + q_cn * grad(u + u_old)
        centre[n] = u[ncell // 2]
        if n in wanted:
            profiles[wanted[n]] = u.copy()
    return y, profiles, centre, dt


@pytest.fixture(scope="module")
def fd_poiseuille():
    """FD reference for Poiseuille start-up with (beta_s, E) = (0.1, 0.5), g chosen so that U0 = 1."""
    lam = 0.5
    return lam, _fd_channel(0.1, lam, [T * lam for T in T_CHECK], g=8.0)


def test_poiseuille_matches_finite_differences(fd_poiseuille):
    """Waters-King series vs our staggered FD solution at T = 0.2, 1, 2, 6, to 1e-4 U0 (U0 = 1 here)."""
    lam, (y, profiles, _, _) = fd_poiseuille
    for T in T_CHECK:
        series = poiseuille_startup(y, T * lam, 1.0, 1.0, 0.1, 0.9, lam, 8.0)
        assert np.max(np.abs(series - profiles[T * lam])) < 1e-4, T


def test_poiseuille_overshoot_matches_finite_differences(fd_poiseuille):
    """The series' centre-line overshoot (peak value and time) vs the FD history, and that it is > 1.5 U0."""
    lam, (_, _, centre, dt) = fd_poiseuille
    i_fd = int(np.argmax(centre))
    T_grid = np.arange(0.0, 3.0, 0.005)
    u_c = np.array([poiseuille_startup(0.5, T * lam, 1.0, 1.0, 0.1, 0.9, lam, 8.0) for T in T_grid])
    i = int(np.argmax(u_c))
    # Parabolic refinement of the sampled maximum.
    um, u0, up = u_c[i - 1:i + 2]
    peak = u0 + 0.125 * (up - um) ** 2 / (2.0 * u0 - um - up)
    assert peak > 1.5
    assert abs(peak - centre[i_fd]) < 1e-4
    assert abs(T_grid[i] - i_fd * dt / lam) < 0.01


@pytest.mark.parametrize("beta_s, lam", [(0.1, 0.5), (0.5, 0.05)])
def test_couette_matches_finite_differences(beta_s, lam):
    """Couette start-up series vs our staggered FD solution at T = 0.2, 1, 2, 6, to 1e-4 U (U = 1)."""
    y, profiles, _, _ = _fd_channel(beta_s, lam, [T * lam for T in T_CHECK], u_top=1.0)
    for T in T_CHECK:
        series = couette_startup(y, T * lam, 1.0, 1.0, beta_s, 1.0 - beta_s, lam, 1.0)
        assert np.max(np.abs(series - profiles[T * lam])) < 1e-4, (T, beta_s, lam)


Y = np.linspace(0.0, 1.0, 101)
VISCO = [(0.1, 0.9, 0.5), (0.5, 0.5, 0.05), (0.0, 1.0, 0.2), (1.0, 0.0, 0.3)]  # (eta_s, eta_p, lam)


@pytest.mark.parametrize("eta_s, eta_p, lam", VISCO)
def test_large_time_gives_steady_profiles(eta_s, eta_p, lam):
    """t -> large reproduces the steady profiles (steady_poiseuille, linear Couette, V(2Y - 1)) to 1e-8."""
    L, rho, g, U = 2.0, 1.5, 0.7, 1.3
    eta_0 = eta_s + eta_p
    t = 200.0 * max(lam, 1.0) * rho * L**2 / eta_0
    y = Y * L
    u_s = steady_poiseuille(y, L, rho, eta_0, g)
    scale = rho * g * L**2 / (8.0 * eta_0)
    assert np.max(np.abs(poiseuille_startup(y, t, L, rho, eta_s, eta_p, lam, g) - u_s)) < 1e-8 * scale
    assert np.max(np.abs(couette_startup(y, t, L, rho, eta_s, eta_p, lam, U) - U * Y)) < 1e-8 * U
    sym = couette_startup_symmetric(y, t, L, rho, eta_s, eta_p, lam, U)
    assert np.max(np.abs(sym - U * (2.0 * Y - 1.0))) < 1e-8 * U
    assert np.allclose(poiseuille_startup(y, math.inf, L, rho, eta_s, eta_p, lam, g), u_s, rtol=0, atol=1e-15)


@pytest.mark.parametrize("eta_s, eta_p, lam", VISCO)
def test_initial_state_is_rest(eta_s, eta_p, lam):
    """t = 0 gives u = 0: Poiseuille to 1e-6 U0 (also as a plain 2000-term sum), Couette to 1e-3 U inside."""
    y = Y
    assert np.max(np.abs(poiseuille_startup(y, 0.0, 1.0, 1.0, eta_s, eta_p, lam, 8.0))) < 1e-6
    assert np.max(np.abs(poiseuille_startup(y, 0.0, 1.0, 1.0, eta_s, eta_p, lam, 8.0, nmax=2000))) < 1e-6
    inner = (Y >= 0.05) & (Y <= 0.95)
    assert np.max(np.abs(couette_startup(y[inner], 0.0, 1.0, 1.0, eta_s, eta_p, lam, 1.0))) < 1e-3
    plain = couette_startup(y[inner], 0.0, 1.0, 1.0, eta_s, eta_p, lam, 1.0, nmax=4000)
    assert np.max(np.abs(plain)) < 1e-3


def test_walls_are_no_slip():
    """For t > 0 the series satisfy the wall conditions u(0) = 0, u(L) = U (or -V, +V)."""
    for t in (1e-3, 0.1, 1.0):
        assert np.allclose(poiseuille_startup([0.0, 1.0], t, 1.0, 1.0, 0.1, 0.9, 0.5, 8.0), 0.0, atol=1e-12)
        u = couette_startup([0.0, 1.0], t, 1.0, 1.0, 0.1, 0.9, 0.5, 2.0)
        assert np.allclose(u, [0.0, 2.0], atol=1e-9)
        sym = couette_startup_symmetric([0.0, 1.0], t, 1.0, 1.0, 0.1, 0.9, 0.5, 2.0)
        assert np.allclose(sym, [-2.0, 2.0], atol=1e-9)


def _newtonian_series(Y, s, kind, nterms=20000):
    """Plain Morris et al. (1997) Newtonian series summed term by term here, s = nu t / L^2."""
    n = np.arange(1, nterms + 1)
    if kind == "poiseuille":
        N = (2 * n - 1) * np.pi
        return 4 * Y * (1 - Y) - 32 * np.sin(np.outer(Y, N)) @ (np.exp(-N * N * s) / N**3)
    N = n * np.pi
    return Y - np.sin(np.outer(Y, N)) @ (2 * (-1.0) ** (n + 1) / N * np.exp(-N * N * s))


@pytest.mark.parametrize("t", [0.005, 0.05, 0.3])
def test_newtonian_limit(t):
    """eta_p -> 0 and lam = 0 both reproduce the Newtonian series (summed independently here) to ~1e-7."""
    Yi = np.linspace(0.0, 0.9, 46)  # away from the moving wall, where the plain Couette sum converges slowly
    eta_s, rho = 0.8, 1.0
    s = eta_s * t / rho
    ref_p, ref_c = _newtonian_series(Yi, s, "poiseuille"), _newtonian_series(Yi, s, "couette")
    U0 = rho * 8.0 / (8.0 * eta_s)
    for eta_p, lam in [(0.0, 0.5), (1e-9, 0.5), (0.0, 0.0)]:
        u_p = poiseuille_startup(Yi, t, 1.0, rho, eta_s, eta_p, lam, 8.0) / U0
        u_c = couette_startup(Yi, t, 1.0, rho, eta_s, eta_p, lam, 1.0)
        assert np.max(np.abs(u_p - ref_p)) < 1e-7, (eta_p, lam)
        assert np.max(np.abs(u_c - ref_c)) < 1e-7, (eta_p, lam)
    # lam -> 0 with eta_p > 0 also tends to the Newtonian series with eta_0.
    u_p = poiseuille_startup(Yi, t, 1.0, rho, 0.5, 0.3, 1e-9, 8.0) / U0
    assert np.max(np.abs(u_p - ref_p)) < 1e-6


def test_adaptive_truncation_matches_brute_force_sum():
    """The accelerated adaptive sum equals the plain series summed with 2e5 terms (Waters-King, Couette)."""
    Yi = np.linspace(0.0, 1.0, 11)
    for beta_s, lam in [(0.1, 0.5), (0.5, 0.05), (0.9, 2.0)]:
        for t in (0.01 * lam, 0.3 * lam, 2.0 * lam):
            args = (t, 1.0, 1.0, beta_s, 1.0 - beta_s, lam)
            fast, plain = poiseuille_startup(Yi, *args, 8.0), poiseuille_startup(Yi, *args, 8.0, nmax=200000)
            assert np.max(np.abs(fast - plain)) < 1e-9
            inner = Yi[:-1]  # the plain Couette sum converges like 1/n at the moving wall
            fast, plain = couette_startup(inner, *args, 1.0), couette_startup(inner, *args, 1.0, nmax=200000)
            assert np.max(np.abs(fast - plain)) < 1e-9


def test_mode_factor_all_regimes():
    """Mode factor exp(-aT/2)[cosh(gT/2) + c sinh(gT/2)/g] vs complex arithmetic, and its critical limit."""
    from sphve.validation.analytic import _mode_factor

    rng = np.random.default_rng(1)
    a = rng.uniform(0.5, 6.0, 400)
    x = a * a / 4.0 * rng.uniform(0.2, 3.0, 400)  # over- and under-damped around the critical x = a^2/4
    c = rng.uniform(-3.0, 3.0, 400)
    for T in (0.05, 0.7, 3.0, 12.0):
        g = np.sqrt((a * a - 4.0 * x).astype(complex))
        naive = (np.exp(-0.5 * a * T) * (np.cosh(0.5 * g * T) + c / g * np.sinh(0.5 * g * T))).real
        got = _mode_factor(a, c, x, a * a - 4.0 * x - c * c, T)
        assert np.max(np.abs(got - naive)) < 1e-12
        crit = _mode_factor(a, c, a * a / 4.0, -c * c, T)
        assert np.max(np.abs(crit - np.exp(-0.5 * a * T) * (1.0 + 0.5 * c * T))) < 1e-13
    # Very stiff over-damped modes neither overflow nor lose the slow branch.
    x = np.array([1e12])
    F = _mode_factor(1.0 + 0.1 * x, 1.0 - 1.9 * x, x, 4.0 * (0.1 - 1.0) * x * x, 50.0)
    assert np.isfinite(F).all() and F[0] == pytest.approx(-9.0 * np.exp(-500.0), rel=1e-6)


def test_critical_damping_is_continuous():
    """A mode with a^2 = 4 E N^2 exactly (n = 1, beta_s = 0.1) gives a velocity continuous in E."""
    beta = 0.1
    x_c = ((4.0 - 2.0 * beta) - np.sqrt((4.0 - 2.0 * beta) ** 2 - 4.0 * beta**2)) / (2.0 * beta**2)
    E_c = x_c / np.pi**2  # then (1 + beta E pi^2)^2 = 4 E pi^2
    assert (1.0 + beta * x_c) ** 2 == pytest.approx(4.0 * x_c, rel=1e-12)
    y = np.linspace(0.0, 1.0, 21)
    for t in (0.3 * E_c, 3.0 * E_c):
        ref_p = poiseuille_startup(y, t, 1.0, 1.0, beta, 1.0 - beta, E_c, 8.0)
        ref_c = couette_startup(y, t, 1.0, 1.0, beta, 1.0 - beta, E_c, 1.0)
        for f in (1.0 - 1e-7, 1.0 + 1e-7):
            u_p = poiseuille_startup(y, t, 1.0, 1.0, beta, 1.0 - beta, E_c * f, 8.0)
            u_c = couette_startup(y, t, 1.0, 1.0, beta, 1.0 - beta, E_c * f, 1.0)
            assert np.max(np.abs(u_p - ref_p)) < 1e-6 and np.max(np.abs(u_c - ref_c)) < 1e-6


@pytest.mark.parametrize("t", [0.0, 0.01, 0.2, 1.0, 5.0])
def test_symmetric_couette_is_antisymmetric(t):
    """u(L - y) = -u(y) for walls at -V/+V, and it equals V[phi(y) - phi(L - y)] from couette_startup."""
    L, V = 2.0, 0.8
    y = np.linspace(0.0, L, 81)
    u = couette_startup_symmetric(y, t, L, 1.0, 0.2, 0.8, 0.4, V)
    assert np.max(np.abs(u + u[::-1])) < 1e-12
    phi = couette_startup(y, t, L, 1.0, 0.2, 0.8, 0.4, 1.0)
    assert np.max(np.abs(u - V * (phi - phi[::-1]))) < 1e-12


def _rk4_conformation(t_end, lam, gamma_dot, nsteps=4000):
    """RK4 integration of dc/dt = k.c + c.k^T + (I - c)/lam from c = I, k = [[0, gamma_dot, 0], 0, 0]."""
    k = np.zeros((3, 3))
    k[0, 1] = gamma_dot

    def rhs(c):
        return k @ c + c @ k.T + (np.eye(3) - c) / lam

    c, h = np.eye(3), t_end / nsteps
    for _ in range(nsteps):
        k1 = rhs(c)
        k2 = rhs(c + 0.5 * h * k1)
        k3 = rhs(c + 0.5 * h * k2)
        k4 = rhs(c + h * k3)
        c = c + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return c


@pytest.mark.parametrize("lam, gamma_dot, t", [(0.5, 2.0, 0.3), (0.5, 2.0, 3.0), (2.0, -1.5, 1.0)])
def test_homogeneous_shear_matches_rk4(lam, gamma_dot, t):
    """Closed-form Oldroyd-B shear start-up vs a direct RK4 integration of the conformation equation."""
    c = _rk4_conformation(t, lam, gamma_dot)
    exact = homogeneous_shear_conformation(t, lam, gamma_dot)
    for key, (i, j) in {"c_xx": (0, 0), "c_xy": (0, 1), "c_yy": (1, 1), "c_zz": (2, 2)}.items():
        assert abs(exact[key] - c[i, j]) < 1e-10 * max(1.0, abs(c[i, j])), key
    assert abs(c[0, 2]) < 1e-14 and abs(c[1, 2]) < 1e-14


def test_homogeneous_shear_steady_and_arrays():
    """t = inf gives c_xx = 1 + 2 Wi^2, c_xy = Wi; array times are accepted and t = 0 gives the identity."""
    lam, gd = 0.5, 3.0
    wi = lam * gd
    steady = homogeneous_shear_conformation(math.inf, lam, gd)
    assert steady["c_xx"] == pytest.approx(1.0 + 2.0 * wi**2) and steady["c_xy"] == pytest.approx(wi)
    c = homogeneous_shear_conformation(np.array([0.0, 1.0, np.inf]), lam, gd)
    assert c["c_xx"][0] == 1.0 and c["c_xy"][0] == 0.0 and c["c_xx"][2] == pytest.approx(1.0 + 2.0 * wi**2)
    assert np.all(c["c_yy"] == 1.0) and np.all(c["c_zz"] == 1.0)
    newt = homogeneous_shear_conformation(1.0, 0.0, gd)
    assert newt["c_xx"] == 1.0 and newt["c_xy"] == 0.0


def test_invalid_parameters_raise():
    """Non-physical parameters are rejected instead of giving a meaningless series."""
    with pytest.raises(ValueError):
        poiseuille_startup(0.5, -1.0, 1.0, 1.0, 0.1, 0.9, 0.5, 1.0)
    with pytest.raises(ValueError):
        couette_startup(0.5, 1.0, 1.0, 1.0, 0.0, 0.0, 0.5, 1.0)


@pytest.mark.parametrize("phi", [0.027, 0.064, 0.125, 0.216])
def test_cubic_array_drag_series_matches_zick_homsy(phi):
    """Sangani-Acrivos series vs Zick & Homsy (1982) Table 2: 0.1% up to phi = 0.125, 1% at 0.216."""
    tol = 1e-3 if phi <= 0.125 else 1e-2
    assert analytic.cubic_array_drag(phi) == pytest.approx(analytic.ZICK_HOMSY_SC[phi], rel=tol)


def test_cubic_array_drag_dilute_limit_and_range():
    """Hasimoto's leading term K ~ 1/(1 - 1.7601 phi^(1/3)) as phi -> 0; out-of-range phi is refused."""
    phi = 1e-6
    assert analytic.cubic_array_drag(phi) == pytest.approx(1 / (1 - 1.7601 * phi ** (1 / 3)), rel=1e-5)
    with pytest.raises(ValueError, match="phi"):
        analytic.cubic_array_drag(0.3)


def test_sliding_wall_series_against_goldman_cox_brenner():
    """Chaoui & Feuillebois's near-contact series for a sphere sliding along a wall without rotating against
    Goldman, Cox & Brenner's exact table (O'Neill's series; docs/references.md): the force within 0.15% at
    every tabulated gap up to 0.5431 a, the torque within 0.3% up to 0.0453 a and 4% at 0.1276 a; refused
    where it has not been checked."""
    from sphve.validation.analytic import GCB_SLIDING, sliding_wall_force, sliding_wall_torque

    for gap, force, torque in GCB_SLIDING:
        assert abs(sliding_wall_force(gap) / force - 1) < 1.5e-3
        if torque is not None:
            assert abs(sliding_wall_torque(gap) / torque - 1) < (3e-3 if gap < 0.05 else 0.04)
    with pytest.raises(ValueError, match="gap/a"):
        sliding_wall_force(0.7)
    with pytest.raises(ValueError, match="gap/a"):
        sliding_wall_torque(0.2)


def test_wall_resistance_series_against_goldman_cox_brenner():
    """O'Neill's and Dean & O'Neill's series (`wall_resistance`) against Goldman, Cox & Brenner's Tables 1-2
    (tabulated at round alpha, h/a = cosh alpha; 5 digits, so within 2e-4), reciprocity F*_r = (4/3) T*_t
    (the two come from separate solutions), Faxen's far field to O((a/h)^5) and the near-contact constants of
    Chaoui & Feuillebois (F*_t - (8/15) ln e -> -0.954294, T*_t + (1/10) ln e -> -0.192953)."""
    import math

    from sphve.validation.wall_resistance import translation, wall_resistance

    gcb = ((0.08, -4.0223, 0.38494, 0.51326, -2.6793), (0.1, -3.7863, 0.34187, 0.45582, -2.5056),
           (0.3, -2.6475, 0.14552, 0.19403, -1.6996), (0.5, -2.1514, 0.073718, 0.098291, -1.3877))
    for alpha, *ref in gcb:
        got = wall_resistance(math.cosh(alpha) - 1.0)
        for x, r in zip(got, ref, strict=True):
            assert x == pytest.approx(r, rel=2e-4)
    for gap in (0.003, 0.1, 0.5, 2.0):
        ft, tt, fr, tr = wall_resistance(gap)
        assert fr == pytest.approx(4.0 * tt / 3.0, rel=1e-10)
    s = 1.0 / 20.0
    faxen = -1 / (1 - 9 / 16 * s + s**3 / 8 - 45 / 256 * s**4 - s**5 / 16)
    assert translation(20.0)[0] == pytest.approx(faxen, rel=1e-6)
    e = 1e-4
    ft, tt, _, _ = wall_resistance(e)
    assert ft - 8 / 15 * math.log(e) == pytest.approx(-0.954294, abs=3e-3)
    assert tt + 0.1 * math.log(e) == pytest.approx(-0.192953, abs=3e-3)
    with pytest.raises(ValueError, match="h/a"):
        translation(1.0)


def test_sliding_pair_table_against_jeffrey_onishi_forms():
    """Y11A - Y12A of two equal spheres (Wilson's Lamb's-method values, docs/references.md): the interpolant
    returns the table at its gaps; leaving a row out, the linear rule for the remainder Y - (1/3) ln(a/gap)
    predicts it within 0.1% (so it is good to that between rows); at 0.05 a the table sits within 0.5% of
    Jeffrey & Onishi's near-contact form (1/3) ln(a/gap) + 0.9983171 + 0.2736520 (Townsend's constants: its
    neglected terms are O(gap ln gap)); refused outside 0.05-1 a."""
    import math

    from sphve.validation.analytic import JO_YA_EQUAL, sliding_pair_force

    for gap, y11, y12 in JO_YA_EQUAL:
        assert sliding_pair_force(gap) == pytest.approx(y11 - y12, rel=1e-12)
    rest = {g: y11 - y12 - math.log(1 / g) / 3 for g, y11, y12 in JO_YA_EQUAL}
    for left, mid, right in ((0.1, 0.2, 0.3), (0.2, 0.3, 0.5)):
        slope = (rest[right] - rest[left]) / (right - left)
        guess = rest[left] + slope * (mid - left) + math.log(1 / mid) / 3
        assert abs(guess / sliding_pair_force(mid) - 1) < 1e-3
    near = math.log(1 / 0.05) / 3 + 0.9983171 + 0.2736520
    assert abs(near / sliding_pair_force(0.05) - 1) < 5e-3
    with pytest.raises(ValueError, match="gap/a"):
        sliding_pair_force(0.02)
    with pytest.raises(ValueError, match="gap/a"):
        sliding_pair_force(1.5)
