"""The relative trajectory of two equal free spheres in Newtonian simple shear, Batchelor & Green (1972):
dr/dt = Omega x r + E.r - [A(r) r r / r^2 + B(r) (I - r r / r^2)].E.r (physics.md 8.7, memory-grade), with
the far-field series A = 5/r^3 - 8/r^5 + 25/r^6, B = 16/(3 r^5) (r in radii), valid for r >~ 3 a. A
report-only reference for pair-le-newtonian's way in (issue 29): the far-field path from the case's start
to |X| = 3 a, where the series' neglected terms are O(r^-8); the closer part of the path needs the exact
functions, which physics.md does not give."""

import numpy as np

#: Shear rate 1 along x, gradient z (pair-le-newtonian's): u = z e_x.
VELOCITY_GRADIENT = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])


def far_field_mobility(r):
    """Batchelor & Green's A(r), B(r) from their far-field series (r the centre distance over a)."""
    return 5.0 / r ** 3 - 8.0 / r ** 5 + 25.0 / r ** 6, 16.0 / (3.0 * r ** 5)


def relative_velocity(rvec, gradient=VELOCITY_GRADIENT, mobility=far_field_mobility):
    """dr/dt of the separation ``rvec`` (sphere 1 minus sphere 0) in the linear flow u = gradient . r."""
    r = float(np.linalg.norm(rvec))
    e = rvec / r
    E = 0.5 * (gradient + gradient.T)
    Er = E @ rvec
    A, B = mobility(r)
    return gradient @ rvec - (A * e * (e @ Er) + B * (Er - e * (e @ Er)))


def trajectory(start, x_end, dt=1e-3, mobility=far_field_mobility, max_steps=10 ** 6):
    """Integrate the relative motion (classical RK4, step ``dt`` in 1/gamma) from ``start`` = (X, Y, Z), X > 0
    approaching (Z < 0), until X falls to ``x_end`` (negative: through the passage); rows (t, X, Z)."""
    y = np.asarray(start, dtype=float)
    t, rows = 0.0, [(0.0, y[0], y[2])]

    def f(v):
        return relative_velocity(v, mobility=mobility)

    for _ in range(max_steps):
        if y[0] <= x_end:
            break
        k1 = f(y)
        k2 = f(y + 0.5 * dt * k1)
        k3 = f(y + 0.5 * dt * k2)
        k4 = f(y + dt * k3)
        y = y + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += dt
        rows.append((t, y[0], y[2]))
    return np.asarray(rows)


def crossing(xs, zs, x, last=False):
    """zs where the sampled curve xs first (``last``: last) crosses x, linearly interpolated; None if it
    does not. The one interpolation of the pair trajectories' measures (`z_at`, `shortrange_cases`)."""
    xs = np.asarray(xs, dtype=float)
    hit = np.flatnonzero((xs[:-1] - x) * (xs[1:] - x) <= 0)
    if not len(hit):
        return None
    j = hit[-1] if last else hit[0]
    w = 0.0 if xs[j + 1] == xs[j] else (x - xs[j]) / (xs[j + 1] - xs[j])
    return float(zs[j] + w * (zs[j + 1] - zs[j]))


def z_at(path, x):
    """Z where the path (rows t, X, Z, |X| decreasing) crosses |X| = x, linearly interpolated; None if not."""
    return crossing(np.abs(path[:, 1]), path[:, 2], x)
