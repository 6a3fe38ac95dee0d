"""Fluid rates: acceleration (paper Eq. 1) and conformation rate (Eq. 5-6) in one fused pair pass.

The terms of Eq. 1 and the velocity gradient of Eq. 5 share every pair's distance, unit vector and
W', so one loop evaluates them all (each term is marked below). Optional inputs are ``None`` in
scenes that lack them; numba prunes those branches at compile time, so a Newtonian scene compiles a
variant with no conformation work and a periodic box one with no wall code.
"""

import numpy as np
from numba import njit

from ..kernel import dw_quintic
from .noslip import wall_relative_velocity

DIM = 3.0  # D in the (D+2) factor of the Hu-Adams viscous term


@njit(cache=True)
def fluid_rates(n_owned, x, v, kind, body, pd2, inv_d, taud2, c, start, order, cell, ncell,
                r_cut, hinv, dw_norm, inv_mass, eta_s, inv_lam, body_force,
                wall_point, wall_normal, wall_vel, ratio_cap):
    """Acceleration of every owned fluid particle and, with a polymer, dc/dt (Eq. 1, 5, 6).

    Boundary neighbours take the fluid particle's d and stress (Neumann variant, physics.md 3.3) and
    the Morris artificial velocity (Eq. in Sec. II.B). Returns (acc, cdot); cdot has no columns without c.
    """
    acc = np.zeros((n_owned, 3))
    ncomp = 6 if c is not None else 0
    cdot = np.zeros((n_owned, ncomp))
    rc2 = r_cut * r_cut
    visc = (DIM + 2.0) * eta_s
    nx, ny, nz = ncell[0], ncell[1], ncell[2]
    for i in range(n_owned):
        if kind[i] != 0:
            continue
        xi = x[i]
        vi = v[i]
        pi_ = pd2[i]
        id2i = inv_d[i] * inv_d[i]
        fx = 0.0
        fy = 0.0
        fz = 0.0
        k00 = k01 = k02 = k10 = k11 = k12 = k20 = k21 = k22 = 0.0
        for cx in range(max(cell[i, 0] - 1, 0), min(cell[i, 0] + 2, nx)):
            for cy in range(max(cell[i, 1] - 1, 0), min(cell[i, 1] + 2, ny)):
                for cz in range(max(cell[i, 2] - 1, 0), min(cell[i, 2] + 2, nz)):
                    f = (cx * ny + cy) * nz + cz
                    for k in range(start[f], start[f + 1]):
                        j = order[k]
                        rx = xi[0] - x[j, 0]
                        ry = xi[1] - x[j, 1]
                        rz = xi[2] - x[j, 2]
                        r2 = rx * rx + ry * ry + rz * rz
                        if r2 >= rc2 or j == i:
                            continue
                        r = np.sqrt(r2)
                        ex = rx / r
                        ey = ry / r
                        ez = rz / r
                        dw = dw_quintic(r, hinv, dw_norm)
                        boundary = False
                        if wall_point is not None:
                            boundary = kind[j] != 0
                        if boundary:
                            # Morris no-slip; boundary particle takes d_i and the stress of i.
                            b = body[j]
                            ux, uy, uz = wall_relative_velocity(xi, x[j], vi, wall_point[b],
                                                                wall_normal[b], wall_vel[b], ratio_cap)
                            pj = pi_
                            id2j = id2i
                            idj = inv_d[i]
                            jj = i
                        else:
                            ux = vi[0] - v[j, 0]
                            uy = vi[1] - v[j, 1]
                            uz = vi[2] - v[j, 2]
                            pj = pd2[j]
                            id2j = inv_d[j] * inv_d[j]
                            idj = inv_d[j]
                            jj = j
                        # Eq. (1), pressure term: -(P_i/d_i^2 + P_j/d_j^2) W' e_ij
                        s = -(pi_ + pj) * dw
                        # Eq. (1), viscous term (Hu-Adams): (D+2) eta_s (1/d_i^2+1/d_j^2) (e.v)/r W' e
                        s += visc * (id2i + id2j) * (ex * ux + ey * uy + ez * uz) / r * dw
                        fx += s * ex
                        fy += s * ey
                        fz += s * ez
                        if taud2 is not None:
                            # Eq. (1), polymer term: (tau_i/d_i^2 + tau_j/d_j^2) . e_ij W'
                            t0 = (taud2[i, 0] + taud2[jj, 0]) * dw
                            t1 = (taud2[i, 1] + taud2[jj, 1]) * dw
                            t2 = (taud2[i, 2] + taud2[jj, 2]) * dw
                            t3 = (taud2[i, 3] + taud2[jj, 3]) * dw
                            t4 = (taud2[i, 4] + taud2[jj, 4]) * dw
                            t5 = (taud2[i, 5] + taud2[jj, 5]) * dw
                            fx += t0 * ex + t1 * ey + t2 * ez
                            fy += t1 * ex + t3 * ey + t4 * ez
                            fz += t2 * ex + t4 * ey + t5 * ez
                        if c is not None:
                            # Eq. (5), velocity gradient: kappa_ab = -sum_j (1/d_j) (v_ij)_a (e_ij)_b W'
                            g = -idj * dw
                            k00 += g * ux * ex
                            k01 += g * ux * ey
                            k02 += g * ux * ez
                            k10 += g * uy * ex
                            k11 += g * uy * ey
                            k12 += g * uy * ez
                            k20 += g * uz * ex
                            k21 += g * uz * ey
                            k22 += g * uz * ez
        acc[i, 0] = fx * inv_mass + body_force[0]
        acc[i, 1] = fy * inv_mass + body_force[1]
        acc[i, 2] = fz * inv_mass + body_force[2]
        if c is not None:
            conformation_rate(cdot, i, c, k00, k01, k02, k10, k11, k12, k20, k21, k22, inv_lam)
    return acc, cdot


@njit(inline="always", cache=True)
def conformation_rate(cdot, i, c, k00, k01, k02, k10, k11, k12, k20, k21, k22, inv_lam):
    """Oldroyd-B: dc/dt = kappa.c + c.kappa^T + (1 - c)/lambda (paper Eq. 5)."""
    cxx, cxy, cxz, cyy, cyz, czz = c[i, 0], c[i, 1], c[i, 2], c[i, 3], c[i, 4], c[i, 5]
    # (kappa.c)_ab; the rate is kc + (kc)^T
    a00 = k00 * cxx + k01 * cxy + k02 * cxz
    a01 = k00 * cxy + k01 * cyy + k02 * cyz
    a02 = k00 * cxz + k01 * cyz + k02 * czz
    a11 = k10 * cxy + k11 * cyy + k12 * cyz
    a12 = k10 * cxz + k11 * cyz + k12 * czz
    a10 = k10 * cxx + k11 * cxy + k12 * cxz
    a20 = k20 * cxx + k21 * cxy + k22 * cxz
    a21 = k20 * cxy + k21 * cyy + k22 * cyz
    a22 = k20 * cxz + k21 * cyz + k22 * czz
    cdot[i, 0] = 2.0 * a00 + (1.0 - cxx) * inv_lam
    cdot[i, 1] = a01 + a10 - cxy * inv_lam
    cdot[i, 2] = a02 + a20 - cxz * inv_lam
    cdot[i, 3] = 2.0 * a11 + (1.0 - cyy) * inv_lam
    cdot[i, 4] = a12 + a21 - cyz * inv_lam
    cdot[i, 5] = 2.0 * a22 + (1.0 - czz) * inv_lam
