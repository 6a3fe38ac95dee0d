"""Quintic spline kernel of Morris, Fox & Zhu (1997) with support 3h and exact 3D normalisation."""

import math

from numba import njit

#: Exact 3D normalisation sigma_3 = 1/(120 pi) (Morris's 3/(359 pi) is 0.28% too large; physics.md 2).
SIGMA_3D = 1.0 / (120.0 * math.pi)


def kernel_constants(r_cut):
    """Return (h, 1/h, W normalisation, W' normalisation) for support r_cut = 3h."""
    h = r_cut / 3.0
    w_norm = SIGMA_3D / h**3
    dw_norm = -5.0 * SIGMA_3D / h**4
    return h, 1.0 / h, w_norm, dw_norm


@njit(inline="always", cache=True)
def w_quintic(r, hinv, w_norm):
    """Kernel value W(r) (paper Sec. II.A, quintic spline)."""
    q = r * hinv
    if q >= 3.0:
        return 0.0
    a = 3.0 - q
    s = a * a * a * a * a
    if q < 2.0:
        b = 2.0 - q
        s -= 6.0 * b * b * b * b * b
        if q < 1.0:
            c = 1.0 - q
            s += 15.0 * c * c * c * c * c
    return w_norm * s


@njit(inline="always", cache=True)
def dw_quintic(r, hinv, dw_norm):
    """Kernel derivative W'(r) = dW/dr <= 0 (paper Sec. II.A)."""
    q = r * hinv
    if q >= 3.0:
        return 0.0
    a = 3.0 - q
    s = a * a * a * a
    if q < 2.0:
        b = 2.0 - q
        s -= 6.0 * b * b * b * b
        if q < 1.0:
            c = 1.0 - q
            s += 15.0 * c * c * c * c
    return dw_norm * s


@njit(inline="always", cache=True)
def pos(a):
    """max(a, 0) as a select, so loops using it vectorise."""
    return a if a > 0.0 else 0.0


@njit(inline="always", cache=True)
def _clamps(q):
    """(1 - q)+, (2 - q)+, (3 - q)+ of the quintic spline's three pieces."""
    return pos(1.0 - q), pos(2.0 - q), pos(3.0 - q)


@njit(inline="always", cache=True)
def w_spline(q):
    """Branch-free quintic spline W(q h)/sigma, zero for q >= 3 through the clamps (paper Sec. II.A)."""
    t1, t2, t3 = _clamps(q)
    t12, t22, t32 = t1 * t1, t2 * t2, t3 * t3
    return t32 * t32 * t3 - 6.0 * t22 * t22 * t2 + 15.0 * t12 * t12 * t1


@njit(inline="always", cache=True)
def dw_spline(q):
    """Branch-free W'(q h) / (-5 sigma / h), zero for q >= 3 (the derivative of `w_spline`)."""
    t1, t2, t3 = _clamps(q)
    t12, t22, t32 = t1 * t1, t2 * t2, t3 * t3
    return t32 * t32 - 6.0 * t22 * t22 + 15.0 * t12 * t12
