"""Summation density and the per-particle stress factors derived from it (paper Eq. 2-4, 6)."""

import numpy as np
from numba import njit

from ..kernel import w_quintic


@njit(cache=True)
def number_density(n_owned, x, start, order, cell, ncell, r_cut, hinv, w_norm):
    """Number density d_i = sum_j W_ij over all neighbours, self included (paper Eq. 2)."""
    d = np.empty(n_owned)
    rc2 = r_cut * r_cut
    nx, ny, nz = ncell[0], ncell[1], ncell[2]
    for i in range(n_owned):
        xi0, xi1, xi2 = x[i, 0], x[i, 1], x[i, 2]
        s = 0.0
        for cx in range(max(cell[i, 0] - 1, 0), min(cell[i, 0] + 2, nx)):
            for cy in range(max(cell[i, 1] - 1, 0), min(cell[i, 1] + 2, ny)):
                for cz in range(max(cell[i, 2] - 1, 0), min(cell[i, 2] + 2, nz)):
                    f = (cx * ny + cy) * nz + cz
                    for k in range(start[f], start[f + 1]):
                        j = order[k]
                        r2 = (xi0 - x[j, 0]) ** 2 + (xi1 - x[j, 1]) ** 2 + (xi2 - x[j, 2]) ** 2
                        if r2 < rc2:
                            s += w_quintic(np.sqrt(r2), hinv, w_norm)
        d[i] = s
    return d


@njit(cache=True)
def pressure_factors(d, mass, c_s2, rho0):
    """P_i/d_i^2 with the linear EOS P = c^2 (m d - rho0) (paper Eq. 3-4), and 1/d_i."""
    n = d.shape[0]
    pd2 = np.empty(n)
    inv_d = np.empty(n)
    for i in range(n):
        inv = 1.0 / d[i]
        inv_d[i] = inv
        pd2[i] = c_s2 * (mass * d[i] - rho0) * inv * inv
    return pd2, inv_d


@njit(cache=True)
def polymer_stress_factors(c, inv_d, modulus):
    """tau_i/d_i^2 with tau = (eta_p/lambda)(c - 1) as 6 components xx,xy,xz,yy,yz,zz (paper Eq. 6)."""
    n = c.shape[0]
    t = np.empty((n, 6))
    for i in range(n):
        f = modulus * inv_d[i] * inv_d[i]
        t[i, 0] = f * (c[i, 0] - 1.0)
        t[i, 1] = f * c[i, 1]
        t[i, 2] = f * c[i, 2]
        t[i, 3] = f * (c[i, 3] - 1.0)
        t[i, 4] = f * c[i, 4]
        t[i, 5] = f * (c[i, 5] - 1.0)
    return t
