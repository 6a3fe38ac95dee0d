"""Summation density and the per-particle stress factors derived from it (paper Eq. 2-4, 6)."""

import numpy as np
from numba import njit, prange

from ..core.kernel import w_spline
from ..core.neighbours import home_segments, new_segments, segment_range


@njit(cache=True, parallel=True, fastmath=True)
def number_density(pos, table, kern, part):
    """Number density d_i = sum_j W_ij, self included, of every sorted particle (paper Eq. 2).

    ``pos`` are the sorted `neighbours.Positions`, ``table`` the `neighbours.CellTable`, ``kern`` the
    `model.KernelCoef`.

    Each unordered pair is evaluated once and added to both particles (rows of ghosts are partial
    and dropped by the caller); thread t of part.shape[0] takes a range of home cells and sums into
    part[t] (zeroed here); the total is left in part[0]. The kernel is written branch-free
    (W = 0 beyond r_cut through the clamps) so the loop over a column range vectorises.
    """
    xs, ys, zs = pos.xs, pos.ys, pos.zs
    hinv, w_norm = kern.hinv, kern.w_norm
    rc2 = kern.r_cut * kern.r_cut
    nt = part.shape[0]
    start, home = table.start, table.home
    nh = home.shape[0]
    w0 = w_norm * w_spline(0.0)
    for t in prange(nt):
        d = part[t]
        d[:] = 0.0  # each thread zeroes its own sums
        seg = new_segments(table.k)
        for h in range(t * nh // nt, (t + 1) * nh // nt):
            c = home[h]
            ns = home_segments(c, table, seg)
            for i in range(start[c], start[c + 1]):
                xi, yi, zi = xs[i], ys[i], zs[i]
                di = w0
                for s in range(ns):
                    b, e = segment_range(i, s, seg, xi, yi, zi, zs, rc2)
                    # unsigned indices: no negative-index wraparound, so the loop vectorises
                    for j in range(np.uint64(b), np.uint64(e)):
                        rx = xi - xs[j]
                        ry = yi - ys[j]
                        rz = zi - zs[j]
                        # Eq. (2) with the quintic spline W(r)
                        w = w_norm * w_spline(np.sqrt(rx * rx + ry * ry + rz * rz) * hinv)
                        di += w
                        d[j] += w
                d[i] += di
    for t in range(1, nt):
        part[0] += part[t]


@njit(cache=True, parallel=True)
def pressure_factors(d, mass, c_s2, rho0):
    """P_i/d_i^2 with the linear EOS P = c^2 (m d - rho0) (paper Eq. 3-4), and 1/d_i."""
    n = d.shape[0]
    pd2 = np.empty(n)
    inv_d = np.empty(n)
    for i in prange(n):
        inv = 1.0 / d[i]
        inv_d[i] = inv
        pd2[i] = c_s2 * (mass * d[i] - rho0) * inv * inv
    return pd2, inv_d


@njit(cache=True, parallel=True)
def polymer_stress_factors(c, inv_d, modulus):
    """tau_i/d_i^2 with tau = (eta_p/lambda)(c - 1) as 6 components xx,xy,xz,yy,yz,zz (paper Eq. 6)."""
    n = c.shape[0]
    t = np.empty((n, 6))
    for i in prange(n):
        f = modulus * inv_d[i] * inv_d[i]
        t[i, 0] = f * (c[i, 0] - 1.0)
        t[i, 1] = f * c[i, 1]
        t[i, 2] = f * c[i, 2]
        t[i, 3] = f * (c[i, 3] - 1.0)
        t[i, 4] = f * c[i, 4]
        t[i, 5] = f * (c[i, 5] - 1.0)
    return t
