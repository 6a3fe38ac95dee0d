"""Fluid-boundary pairs (walls and spheres): Eq. 1 and Eq. 5 with the Morris no-slip artificial velocity.

The boundary particle takes the fluid partner's d, P and tau (the authors' "Neumann" treatment,
physics.md 3.3), so each term is the same function as in the fluid-fluid pass (`terms`) with j's factors
set to the fluid particle's. A scalar pass: boundary pairs are a small minority and their velocity rule
branches. A sphere particle's reaction (Eq. 7) is kept per sorted boundary particle.
"""

from collections import namedtuple

import numpy as np
from numba import njit, prange

from ..kernel import dw_quintic
from ..state import SPHERE
from . import terms
from .noslip import sphere_relative_velocity, wall_relative_velocity

#: The cell lists of the boundary pass: fluid and boundary particles sorted by cell (starts and sorted ->
#: row maps), the grid shape, the stencil half-width k and the number of owned rows.
BoundaryCells = namedtuple("BoundaryCells", "fstart fperm bstart bperm ncell k n_owned")
#: The owned + ghost rows the pass reads: positions, velocities, kinds, body indices.
Rows = namedtuple("Rows", "x v kind body")
#: With a polymer: tau/d^2 (rows, 6) and the conformation tensor c (rows, 6); None without one.
PolymerRows = namedtuple("PolymerRows", "taud2 c")


@njit(cache=True, parallel=True)
def boundary_pairs(sums, sf, wf, cells, rows, fac, poly, coef, walls, sph):
    """Add the fluid-boundary pairs to the per-thread sums of `fluid_pairs` (rows: sorted fluid).

    Each fluid particle (sorted by ``cells.fstart``/``fperm``) visits the boundary particles of its full
    stencil (``bstart``/``bperm``), so every fluid-boundary pair is seen once. ``fac`` holds the
    `rates.Factors`, ``poly`` the `PolymerRows` (or None), ``coef`` the `model.PairCoef`, ``walls`` the
    `model.WallTable` and ``sph`` the `model.SphereTable` (either may be None). Fills the per-thread sf
    (nt, nb, 3; no rows without spheres) with the reaction forces on the sorted boundary particles, and the
    per-thread wf (nt, wall planes, 3) with the force the owned fluid exerts on each wall plane (Eq. 7 for
    a wall: the sum of the reactions, the rheometer's wall force).
    """
    rc2 = coef.r_cut * coef.r_cut
    fstart, fperm, bstart, bperm = cells.fstart, cells.fperm, cells.bstart, cells.bperm
    k, n_owned = cells.k, cells.n_owned
    nx, ny, nz = cells.ncell[0], cells.ncell[1], cells.ncell[2]
    nc = nx * ny * nz
    x = rows.x
    nt = sums.shape[0]
    for t in prange(nt):
        A = sums[t]
        SF = sf[t]
        SF[:, :] = 0.0
        WF = wf[t]
        WF[:, :] = 0.0
        for cell in range(t * nc // nt, (t + 1) * nc // nt):
            if fstart[cell] == fstart[cell + 1]:
                continue
            cz = cell % nz
            cy = (cell // nz) % ny
            cx = cell // (ny * nz)
            z0 = max(cz - k, 0)
            z1 = min(cz + k, nz - 1)
            for kf in range(fstart[cell], fstart[cell + 1]):
                f = fperm[kf]
                if sph is None and f >= n_owned:
                    continue  # a ghost fluid particle matters only for an owned sphere's reaction
                for px in range(max(cx - k, 0), min(cx + k, nx - 1) + 1):
                    for py in range(max(cy - k, 0), min(cy + k, ny - 1) + 1):
                        base = (px * ny + py) * nz
                        for kb in range(bstart[base + z0], bstart[base + z1 + 1]):
                            w = bperm[kb]
                            rx = x[f, 0] - x[w, 0]
                            ry = x[f, 1] - x[w, 1]
                            rz = x[f, 2] - x[w, 2]
                            if rx * rx + ry * ry + rz * rz >= rc2:
                                continue
                            on_sphere = rows.kind[w] == SPHERE
                            if f >= n_owned and not (on_sphere and w < n_owned):
                                continue
                            ux, uy, uz, qx, qy, qz = _noslip(f, w, rows, walls, sph)
                            fx, fy, fz, gx, gy, gz = _pair_force(f, (rx, ry, rz), (ux, uy, uz), (qx, qy, qz),
                                                                 fac, poly, coef)
                            if on_sphere and w < n_owned:
                                # Eq. (7): the sphere particle feels the opposite of the force on the fluid
                                SF[kb, 0] -= fx
                                SF[kb, 1] -= fy
                                SF[kb, 2] -= fz
                            if f < n_owned:
                                if not on_sphere and WF.shape[0] > 0:
                                    b = rows.body[w]  # the wall plane: the reaction on it, once per pair
                                    WF[b, 0] -= fx
                                    WF[b, 1] -= fy
                                    WF[b, 2] -= fz
                                A[0, kf] += fx
                                A[1, kf] += fy
                                A[2, kf] += fz
                                if poly is not None:
                                    # Eq. (5) with the artificial velocity and d_w := d_f
                                    if not coef.grad_full:
                                        ux, uy, uz = qx, qy, qz
                                    o0, o1, o2, o3, o4, o5, o6, o7, o8 = terms.gradient(ux, uy, uz,
                                                                                        gx, gy, gz)
                                    gs = -fac.inv_d[f]
                                    A[3, kf] += gs * o0
                                    A[4, kf] += gs * o1
                                    A[5, kf] += gs * o2
                                    A[6, kf] += gs * o3
                                    A[7, kf] += gs * o4
                                    A[8, kf] += gs * o5
                                    A[9, kf] += gs * o6
                                    A[10, kf] += gs * o7
                                    A[11, kf] += gs * o8


@njit(inline="always", cache=True)
def _noslip(f, w, rows, walls, sph):
    """Morris no-slip: u = v_f - v_w (artificial velocity of boundary particle w), and q, the same without
    the rigid rotation across the pair (they differ for a rotating sphere only)."""
    b = rows.body[w]
    ux = uy = uz = qx = qy = qz = 0.0
    if rows.kind[w] == SPHERE:
        if sph is not None:
            ux, uy, uz, qx, qy, qz = sphere_relative_velocity(rows.x[f], rows.x[w], rows.v[f], sph, b)
    elif walls is not None:
        ux, uy, uz = wall_relative_velocity(rows.x[f], rows.x[w], rows.v[f], walls, b)
        qx, qy, qz = ux, uy, uz
    return ux, uy, uz, qx, qy, qz


@njit(inline="always", cache=True)
def _pair_force(f, rv, u, q, fac, poly, coef):
    """Force on fluid particle f from a boundary particle at rv = x_f - x_w seen with the no-slip velocities
    u and q (`_noslip`), and g = W' e; the boundary particle takes f's d, P and tau (physics.md 3.3)."""
    rx, ry, rz = rv
    ux, uy, uz = u
    qx, qy, qz = q
    r = np.sqrt(rx * rx + ry * ry + rz * rz)
    fw = dw_quintic(r, coef.hinv, coef.dw_norm) / r  # W'/r
    gx = fw * rx
    gy = fw * ry
    gz = fw * rz
    pd2 = fac.pd2[f]
    idf = fac.inv_d[f]
    id2 = idf * idf
    sc = terms.pressure(pd2, pd2)  # Eq. (1), pressure, with P_w := P_f, d_w := d_f
    if coef.boundary_morris:
        # Eq. (1), viscous in Morris's form (sphve's default here) with the rotation-free pair velocity q,
        # so that rigid co-rotation of fluid and sphere is force-free
        mv = terms.morris(coef.eta_s, id2, id2, fw)
        fx = sc * gx + mv * qx
        fy = sc * gy + mv * qy
        fz = sc * gz + mv * qz
    else:
        # Eq. (1), viscous, Hu-Adams (model = "paper"); e.u = e.q: the rotation across the pair is normal to e
        sc += terms.hu_adams(coef.visc, id2, id2, rx, ry, rz, ux, uy, uz, 1.0 / (r * r))
        fx = sc * gx
        fy = sc * gy
        fz = sc * gz
    if poly is not None:
        t = poly.taud2
        px, py, pz = terms.polymer(2.0 * t[f, 0], 2.0 * t[f, 1], 2.0 * t[f, 2], 2.0 * t[f, 3], 2.0 * t[f, 4],
                                   2.0 * t[f, 5], gx, gy, gz)  # Eq. (1), polymer, with tau_w := tau_f
        fx += px
        fy += py
        fz += pz
    return fx, fy, fz, gx, gy, gz
