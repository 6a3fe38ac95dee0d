"""The stress tensor of the system: kinetic part plus the pair virial of Eq. 1, split by its terms.

Irving-Kirkwood for pair forces: P = (1/V) [sum_i m (v_i - u(r_i)) (v_i - u(r_i)) + sum_pairs r_ij F_ij],
with F_ij the force on i from j and r_ij = r_i - r_j (across a periodic or Lees-Edwards image, the image's
position and velocity); the stress is sigma = -P. Eq. 1's pair force holds the pressure, viscous and polymer
terms, so their virials are kept apart (the polymer stress is not added again on top). A pair with a ghost
is counted with weight 1/2: the rank (or image) that owns the ghost counts the same pair too.

A rigid sphere: its boundary particles are held by constraint forces whose virial is (quasi-statically,
neglecting the sphere's own inertia) minus the first moment of the forces on them about the centre, so a
fluid-sphere pair counts with the lever r_i - R from the sphere's centre image instead of r_i - r_j
(`boundary_virial`); the stresslet of a force-free sphere comes out of it. The sphere pairs' lubrication
and repulsion add r_ij F_ij across the centres (`terms.short_range.ShortRange.take_virial`), the spheres'
kinetic part M (V - u(R))(V - u(R)).
"""

import numpy as np
from numba import njit

from ..core.geometry import image_of_centre
from ..core.kernel import dw_spline
from ..core.neighbours import home_segments, new_segments, segment_range
from ..core.state import SPHERE
from . import equations
from .boundary import cell_stencil, pair_force_parts, wall_stress
from .noslip import sphere_relative_velocity

#: Rows of the virial: pressure, viscous, polymer; each a row-major 3x3 sum of r_a F_b.
PARTS = ("pressure", "viscous", "polymer")


@njit(cache=True)
def pair_virial(table, pos, perm, n_owned, both, inp, S, coef, mvisc, out):
    """Fill ``out`` (nt, 3, 9) with the sums of r_ij (x) F_ij over the fluid-fluid pairs, by term (`PARTS`),
    in the same loops as `rates.fluid_pairs` (``inp`` its `FluidInputs`, S its stress rows). A pair with a
    ghost counts half where the ghost's rank evaluates it too (both sides; ``both``: the rows that keep
    that rule under the owned-ghost one, or an empty array). Serial (nt
    ranges of home cells in turn): it runs at writer steps only, and a parallel loop would double its
    compile time in `sphve warm`."""
    xs, ys, zs = pos.xs, pos.ys, pos.zs
    us, vs, ws, pd2, id2 = inp.us, inp.vs, inp.ws, inp.pd2, inp.id2
    hinv, dw_norm, visc = coef.hinv, coef.dw_norm, coef.visc
    rc2 = coef.r_cut * coef.r_cut
    nt = out.shape[0]
    start, home = table.start, table.home
    nh = home.shape[0]
    for t in range(nt):
        V = out[t]
        V[:, :] = 0.0
        seg = new_segments(table.k)
        for h in range(t * nh // nt, (t + 1) * nh // nt):
            cell = home[h]
            ns = home_segments(cell, table, seg)
            for i in range(start[cell], start[cell + 1]):
                if perm[i] >= n_owned:
                    continue
                xi, yi, zi = xs[i], ys[i], zs[i]
                for s in range(ns):
                    b, e = segment_range(i, s, seg, xi, yi, zi, zs, rc2)
                    for j in range(b, e):
                        rx = xi - xs[j]
                        ry = yi - ys[j]
                        rz = zi - zs[j]
                        r2 = rx * rx + ry * ry + rz * rz
                        if r2 >= rc2:
                            continue
                        w = 1.0
                        if perm[j] >= n_owned and (not table.once or (both.shape[0] > 0 and both[perm[j]])):
                            w = 0.5  # the ghost's rank evaluates the pair too
                        r = np.sqrt(r2)
                        fw = dw_norm * dw_spline(r * hinv) / r  # W'/r
                        gx, gy, gz = fw * rx, fw * ry, fw * rz  # W' e_ij
                        vx, vy, vz = us[i] - us[j], vs[i] - vs[j], ws[i] - ws[j]
                        sp = equations.pressure(pd2[i], pd2[j])  # Eq. (1), pressure
                        f0 = (sp * gx, sp * gy, sp * gz)
                        if mvisc is None:  # Eq. (1), viscous: Hu-Adams
                            sv = equations.hu_adams(visc, id2[i], id2[j], rx, ry, rz, vx, vy, vz, 1.0 / r2)
                            f1 = (sv * gx, sv * gy, sv * gz)
                        else:  # Morris's form
                            mv = equations.morris(mvisc, id2[i], id2[j], fw)
                            f1 = (mv * vx, mv * vy, mv * vz)
                        f2 = (0.0, 0.0, 0.0)
                        if S is not None:  # Eq. (1), polymer
                            f2 = equations.polymer(S[0, i] + S[0, j], S[1, i] + S[1, j], S[2, i] + S[2, j],
                                               S[3, i] + S[3, j], S[4, i] + S[4, j], S[5, i] + S[5, j],
                                               gx, gy, gz)
                        rr = (rx, ry, rz)
                        for part, ff in ((0, f0), (1, f1), (2, f2)):
                            for a in range(3):
                                for c in range(3):
                                    V[part, 3 * a + c] += w * rr[a] * ff[c]


def kinetic(x, v, kind_is_fluid, mass, rate, z_mid):
    """sum_i m (v_i - u)(v_i - u) over the owned fluid, u = (rate (z - z_mid), 0, 0) the imposed shear
    (rate 0: none), as a 3x3 array."""
    u = v[kind_is_fluid].copy()
    if rate:
        u[:, 0] -= rate * (x[kind_is_fluid, 2] - z_mid)
    return mass * u.T @ u


@njit(cache=True)
def boundary_virial(cells, rows, fac, taud2, coef, sph, p_ref, out):
    """Fill ``out`` (3, 9) with the sums of (r_i - R) (x) F_ib over the pairs of an owned fluid particle i
    and a sphere's boundary particle b (R: the centre image nearest b, Lees-Edwards offset included), by
    term (`PARTS`), with the forces of `boundary.boundary_pairs` (cells: its `BoundaryCells`, rows its
    `Rows`, taud2 tau/d^2 of the rows or None). The pressure part takes P - p_ref: a uniform pressure's
    share is the exact p_ref V_s I, added by the caller, because on the shells' discrete points (rings
    about the body's z axis) the weakly compressible fluid's background pressure would show as a normal-
    stress difference that turns with the sphere (docs/validation.md). Wall particles are skipped (no
    stress is asked with walls). Serial: writer steps only."""
    rc2 = coef.r_cut * coef.r_cut
    fstart, fperm, bstart, bperm = cells.fstart, cells.fperm, cells.bstart, cells.bperm
    k, n_owned = cells.k, cells.n_owned
    nx, ny, nz = cells.ncell[0], cells.ncell[1], cells.ncell[2]
    x, v = rows.x, rows.v
    out[:, :] = 0.0
    polymer = taud2 is not None
    for cell in range(nx * ny * nz):
        cx, cy, z0, z1 = cell_stencil(cell, ny, nz, k)
        for kf in range(fstart[cell], fstart[cell + 1]):
            f = fperm[kf]
            if f >= n_owned:
                continue
            t2 = wall_stress(taud2, f)
            for px in range(max(cx - k, 0), min(cx + k, nx - 1) + 1):
                for py in range(max(cy - k, 0), min(cy + k, ny - 1) + 1):
                    base = (px * ny + py) * nz
                    for kb in range(bstart[base + z0], bstart[base + z1 + 1]):
                        w = bperm[kb]
                        if rows.kind[w] != SPHERE:
                            continue
                        rv = (x[f, 0] - x[w, 0], x[f, 1] - x[w, 1], x[f, 2] - x[w, 2])
                        if rv[0] * rv[0] + rv[1] * rv[1] + rv[2] * rv[2] >= rc2:
                            continue
                        b = rows.body[w]
                        ux, uy, uz, qx, qy, qz = sphere_relative_velocity(x[f], x[w], v[f], sph, b)
                        dp = fac.pd2[f] - p_ref * fac.inv_d[f] * fac.inv_d[f]  # (P_f - p_ref)/d_f^2
                        parts = pair_force_parts(rv, (ux, uy, uz), (qx, qy, qz), dp, fac.inv_d[f], t2,
                                                 polymer, coef)
                        cxr, cyr, czr, _ = image_of_centre(x[w], sph.centre[b], sph.box_length, sph.periodic,
                                                          sph.offset)
                        lever = (x[f, 0] - cxr, x[f, 1] - cyr, x[f, 2] - czr)
                        for part in range(3):
                            ff = parts[part]
                            for a in range(3):
                                for c in range(3):
                                    out[part, 3 * a + c] += lever[a] * ff[c]


def sphere_kinetic(spheres, rate, z_mid):
    """sum_b M_b (V_b - u(R_b))(V_b - u(R_b)) over the spheres (3x3), u the imposed shear as in `kinetic`
    (the rotation's kinetic part, O(Re) of the stress, is left out)."""
    u = spheres.velocity.copy()
    if rate:
        u[:, 0] -= rate * (spheres.centre[:, 2] - z_mid)
    return (spheres.mass[:, None] * u).T @ u
