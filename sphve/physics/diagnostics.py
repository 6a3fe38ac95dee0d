"""Global diagnostics of the per-body writer, one pass each over this rank's rows (reduced by the caller)."""

import math

import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True)
def kinetic_energy(v, mass, select):
    """sum over the rows with ``select`` of m |v|^2 / 2 (the fluid's kinetic energy)."""
    total = 0.0
    for i in prange(v.shape[0]):
        if select[i]:
            total += 0.5 * mass * (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2])
    return total


@njit(cache=True, parallel=True)
def max_density_error(d, mass, rho_ref, select):
    """max over the rows with ``select`` of |m d - rho_ref| / rho_ref (summation density, Eq. 2)."""
    worst = 0.0
    for i in prange(d.shape[0]):
        if select[i]:
            worst = max(worst, abs(mass * d[i] - rho_ref) / rho_ref)
    return worst


@njit(inline="always", cache=True)
def sym3_min_eigenvalue(a, b, c, d, e, f):
    """Smallest eigenvalue of the symmetric matrix [[a, b, c], [b, d, e], [c, e, f]] (trigonometric
    closed form of the characteristic cubic, exact to rounding)."""
    p1 = b * b + c * c + e * e
    q = (a + d + f) / 3.0
    if p1 == 0.0:
        return min(a, min(d, f))
    p2 = (a - q) ** 2 + (d - q) ** 2 + (f - q) ** 2 + 2.0 * p1
    p = math.sqrt(p2 / 6.0)
    inv = 1.0 / p
    b11, b22, b33 = (a - q) * inv, (d - q) * inv, (f - q) * inv
    b12, b13, b23 = b * inv, c * inv, e * inv
    det = b11 * (b22 * b33 - b23 * b23) - b12 * (b12 * b33 - b23 * b13) + b13 * (b12 * b23 - b22 * b13)
    r = max(-1.0, min(1.0, 0.5 * det))
    phi = math.acos(r) / 3.0
    return q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)


@njit(cache=True, parallel=True)
def min_conformation_eigenvalue(c, select):
    """Smallest eigenvalue of the conformation tensors (xx, xy, xz, yy, yz, zz) of the selected rows: it
    must stay > 0 (c is symmetric positive definite for Oldroyd-B)."""
    worst = np.inf
    for i in prange(c.shape[0]):
        if select[i]:
            worst = min(worst, sym3_min_eigenvalue(c[i, 0], c[i, 1], c[i, 2], c[i, 3], c[i, 4], c[i, 5]))
    return worst
