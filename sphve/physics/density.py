"""Summation density and the per-particle stress factors derived from it (paper Eq. 2-4, 6)."""

import numpy as np
from numba import njit, prange

from ..kernel import w_quintic


@njit(cache=True, parallel=True)
def number_density(n_owned, x, start, order, pairs, r_cut, hinv, w_norm, nt):
    """Number density d_i = sum_j W_ij over all neighbours, self included (paper Eq. 2).

    Each unordered pair is evaluated once and added to both particles (ghost rows are dropped);
    threads work on disjoint ranges of cell pairs with private accumulators.
    """
    rc2 = r_cut * r_cut
    npairs = pairs.shape[0]
    part = np.zeros((nt, n_owned))
    w0 = w_quintic(0.0, hinv, w_norm)
    for t in prange(nt):
        d = part[t]
        for p in range(t * npairs // nt, (t + 1) * npairs // nt):
            c1, c2 = pairs[p, 0], pairs[p, 1]
            same = c1 == c2
            for ia in range(start[c1], start[c1 + 1]):
                a = order[ia]
                own_a = a < n_owned
                if same and own_a:
                    d[a] += w0
                xa0, xa1, xa2 = x[a, 0], x[a, 1], x[a, 2]
                for ib in range(ia + 1 if same else start[c2], start[c2 + 1]):
                    b = order[ib]
                    r2 = (xa0 - x[b, 0]) ** 2 + (xa1 - x[b, 1]) ** 2 + (xa2 - x[b, 2]) ** 2
                    if r2 < rc2:
                        w = w_quintic(np.sqrt(r2), hinv, w_norm)
                        if own_a:
                            d[a] += w
                        if b < n_owned:
                            d[b] += w
    out = np.zeros(n_owned)
    for t in range(nt):
        out += part[t]
    return out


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
