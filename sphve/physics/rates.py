"""Fluid rates: acceleration (paper Eq. 1) and conformation rate (Eq. 5-6) from fused pair passes.

The terms of Eq. 1 and the velocity gradient of Eq. 5 share every pair's distance, unit vector and
W', so one loop evaluates them all (each term is marked below). Fluid-fluid pairs run in a
vectorised loop over the z-sorted column ranges of `neighbours` (each unordered pair once, Newton's
third law); pairs with a wall or sphere boundary particle, a small minority, run in a second, scalar
pass. Optional inputs are ``None`` in scenes that lack them; numba prunes those branches at compile
time, so a Newtonian scene compiles a variant with no conformation work and a periodic box one with
no boundary pass at all.
"""

import numpy as np
from numba import njit, prange

from ..kernel import dw_quintic, dw_spline
from ..neighbours import home_segments, new_segments, segment_range
from .noslip import sphere_relative_velocity, wall_relative_velocity

DIM = 3.0  # D in the (D+2) factor of the Hu-Adams viscous term

#: Row length of the per-home-cell scatter buffer of `fluid_pairs`. A compile-time constant, so LLVM
#: can prove the buffer's rows disjoint and vectorise the pair loop; segments beyond it start a new
#: group (a handful of particles per cell, ~13 columns of ~40 candidates: ~500 per home cell).
BUF = 1032


def check_buffer(table):
    """Raise if a column of 2k+1 cells holds more particles than the scatter buffer of `fluid_pairs`."""
    start, ncell, k = table[0], table[4], table[5]
    counts = np.diff(start).reshape(tuple(ncell))
    run = np.cumsum(np.pad(counts, ((0, 0), (0, 0), (1, 0))), axis=2)
    w = min(2 * k + 1, int(ncell[2]))
    longest = int((run[:, :, w:] - run[:, :, :-w]).max()) if counts.size else 0
    if longest > BUF:
        raise RuntimeError(f"a cell column holds {longest} particles, more than the pair buffer ({BUF}): "
                           "the particles have clustered far beyond SPH densities")


@njit(cache=True, parallel=True, fastmath=True)
def fluid_pairs(table, xs, ys, zs, us, vs, ws, pd2, id2, idd, S, r_cut, hinv, dw_norm, visc, mvisc, acc):
    """Fluid-fluid pair forces (Eq. 1) and velocity-gradient sums (Eq. 5) of the sorted particles.

    Inputs are per sorted particle: position, velocity, P/d^2, 1/d^2, 1/d and, with a polymer, S =
    tau/d^2 as six rows (xx, xy, xz, yy, yz, zz). Fills the per-thread sums acc (nt, 3 or 12, n):
    force (times the mass) and, with a polymer, kappa (row-major 3x3). The partner's share of each pair
    goes to a small buffer that is added to the sums once per home cell, so the inner loop stores to
    one array only; it is branch-free (W' = 0 beyond r_cut through the clamps) and vectorises.
    The caller checks that no segment is longer than BUF (`check_buffer`). visc is (D+2) eta_s of the
    Hu-Adams term; mvisc is None, or eta_s of the Morris form, which then replaces it (visc unused).
    """
    rc2 = r_cut * r_cut
    nt, na = acc.shape[0], acc.shape[1]
    start, home = table[0], table[3]
    nh = home.shape[0]
    for t in prange(nt):
        A = acc[t]
        for row in range(na):  # each thread zeroes its own sums (first touch in the thread)
            A[row, :] = 0.0
        buf = np.zeros(12 * BUF)
        seg = new_segments(table[5])
        jb, je = seg[0], seg[1]
        r1, r2_, r3, r4 = np.uint64(BUF), np.uint64(2 * BUF), np.uint64(3 * BUF), np.uint64(4 * BUF)
        r5, r6, r7, r8 = np.uint64(5 * BUF), np.uint64(6 * BUF), np.uint64(7 * BUF), np.uint64(8 * BUF)
        r9, r10, r11 = np.uint64(9 * BUF), np.uint64(10 * BUF), np.uint64(11 * BUF)
        for h in range(t * nh // nt, (t + 1) * nh // nt):
            cell = home[h]
            ns = home_segments(cell, table, seg)
            g0 = 0
            while g0 < ns:
                # a group of the home cell's segments whose candidates fit the buffer
                g1 = g0
                tot = 0
                while g1 < ns and (g1 == g0 or tot + je[g1] - jb[g1] <= BUF):
                    tot += je[g1] - jb[g1]
                    g1 += 1
                for i in range(start[cell], start[cell + 1]):
                    xi, yi, zi = xs[i], ys[i], zs[i]
                    ui, vi, wi = us[i], vs[i], ws[i]
                    pi, ii2, iid = pd2[i], id2[i], idd[i]
                    s0 = s1 = s2 = s3 = s4 = s5 = 0.0
                    if S is not None:
                        s0, s1, s2, s3, s4, s5 = S[0, i], S[1, i], S[2, i], S[3, i], S[4, i], S[5, i]
                    fx = fy = fz = 0.0
                    k0 = k1 = k2 = k3 = k4 = k5 = k6 = k7 = k8 = 0.0
                    off = 0
                    for s in range(g0, g1):
                        b, e = segment_range(i, s, seg, xi, yi, zi, zs, rc2)
                        ob = np.uint64(off + b - jb[s])
                        bb = np.uint64(b)
                        off += je[s] - jb[s]
                        # unsigned, affine indices: no wraparound, provably disjoint rows -> SIMD
                        for m in range(np.uint64(e - b)):
                            j = bb + m
                            q = ob + m
                            rx = xi - xs[j]
                            ry = yi - ys[j]
                            rz = zi - zs[j]
                            r = np.sqrt(rx * rx + ry * ry + rz * rz)
                            rinv = 1.0 / r
                            fw = dw_norm * dw_spline(r * hinv) * rinv  # W'/r
                            gx = fw * rx  # W' e_ij
                            gy = fw * ry
                            gz = fw * rz
                            vx = ui - us[j]
                            vy = vi - vs[j]
                            vz = wi - ws[j]
                            # Eq. (1), pressure and Hu-Adams viscous terms:
                            # [-(P_i/d_i^2 + P_j/d_j^2) + (D+2) eta_s (1/d_i^2 + 1/d_j^2) (e.v_ij)/r] W' e_ij
                            if mvisc is None:
                                ev = (rx * vx + ry * vy + rz * vz) * rinv * rinv
                                sc = visc * (ii2 + id2[j]) * ev - (pi + pd2[j])
                                ffx = sc * gx
                                ffy = sc * gy
                                ffz = sc * gz
                            else:
                                # Eq. (1), viscous term in Morris et al. (1997)'s form (an option):
                                # eta_s (1/d_i^2 + 1/d_j^2) v_ij W'/r
                                sc = -(pi + pd2[j])
                                mv = mvisc * (ii2 + id2[j]) * fw
                                ffx = sc * gx + mv * vx
                                ffy = sc * gy + mv * vy
                                ffz = sc * gz + mv * vz
                            if S is not None:
                                # Eq. (1), polymer term: (tau_i/d_i^2 + tau_j/d_j^2) . W' e_ij
                                a0 = s0 + S[0, j]
                                a1 = s1 + S[1, j]
                                a2 = s2 + S[2, j]
                                a3 = s3 + S[3, j]
                                a4 = s4 + S[4, j]
                                a5 = s5 + S[5, j]
                                ffx += a0 * gx + a1 * gy + a2 * gz
                                ffy += a1 * gx + a3 * gy + a4 * gz
                                ffz += a2 * gx + a4 * gy + a5 * gz
                            fx += ffx
                            fy += ffy
                            fz += ffz
                            buf[q] -= ffx
                            buf[r1 + q] -= ffy
                            buf[r2_ + q] -= ffz
                            if S is not None:
                                # Eq. (5), velocity gradient: kappa_i = -sum_j (1/d_j) v_ij (x) W' e_ij;
                                # v_ji (x) e_ji = v_ij (x) e_ij, so j gets the same product times 1/d_i
                                o0 = vx * gx
                                o1 = vx * gy
                                o2 = vx * gz
                                o3 = vy * gx
                                o4 = vy * gy
                                o5 = vy * gz
                                o6 = vz * gx
                                o7 = vz * gy
                                o8 = vz * gz
                                jd = idd[j]
                                k0 -= jd * o0
                                k1 -= jd * o1
                                k2 -= jd * o2
                                k3 -= jd * o3
                                k4 -= jd * o4
                                k5 -= jd * o5
                                k6 -= jd * o6
                                k7 -= jd * o7
                                k8 -= jd * o8
                                buf[r3 + q] -= iid * o0
                                buf[r4 + q] -= iid * o1
                                buf[r5 + q] -= iid * o2
                                buf[r6 + q] -= iid * o3
                                buf[r7 + q] -= iid * o4
                                buf[r8 + q] -= iid * o5
                                buf[r9 + q] -= iid * o6
                                buf[r10 + q] -= iid * o7
                                buf[r11 + q] -= iid * o8
                    A[0, i] += fx
                    A[1, i] += fy
                    A[2, i] += fz
                    if S is not None:
                        A[3, i] += k0
                        A[4, i] += k1
                        A[5, i] += k2
                        A[6, i] += k3
                        A[7, i] += k4
                        A[8, i] += k5
                        A[9, i] += k6
                        A[10, i] += k7
                        A[11, i] += k8
                # the partners' shares, once per group
                off = 0
                for s in range(g0, g1):
                    for row in range(na):
                        Ar = A[row]
                        for m in range(je[s] - jb[s]):
                            Ar[jb[s] + m] += buf[row * BUF + off + m]
                            buf[row * BUF + off + m] = 0.0
                    off += je[s] - jb[s]
                g0 = g1


@njit(cache=True, parallel=True)
def sorted_inputs(perm, v, pd2, inv_d, taud2, us, vs, ws, pd2s, id2, idd, S):
    """Gather the per-particle inputs of `fluid_pairs` into sorted order (S: tau/d^2 as six rows)."""
    for k in prange(perm.shape[0]):
        i = perm[k]
        us[k] = v[i, 0]
        vs[k] = v[i, 1]
        ws[k] = v[i, 2]
        pd2s[k] = pd2[i]
        idd[k] = inv_d[i]
        id2[k] = inv_d[i] * inv_d[i]
        if S is not None:
            for m in range(6):
                S[m, k] = taud2[i, m]


@njit(cache=True, parallel=True)
def boundary_pairs(acc, sf, fstart, fperm, bstart, bperm, ncell, k, n_owned, x, v, kind, body, pd2, inv_d,
                   taud2, c, r_cut, hinv, dw_norm, visc, bmvisc, grad_full, wall_point, wall_normal, wall_vel,
                   ratio_cap, wall_floor, sph):
    """Add the fluid-boundary pairs to the per-thread sums of `fluid_pairs` (rows: sorted fluid).

    Each fluid particle (sorted by the cells ``fstart``/``fperm``) visits the boundary particles of
    its full stencil (``bstart``/``bperm``), so every fluid-boundary pair is seen once. Indices into
    x, v, ... are rows of the rank's owned + ghost arrays. Fills the per-thread sf (nt, nb, 3; no rows
    without spheres) with the reaction forces on the sorted boundary particles. ``bmvisc`` is None for the
    Hu-Adams viscous form in these pairs, else eta_s of Morris's form (``fluid.boundary_viscous_form``);
    ``grad_full`` selects v_A - v_B (True) or the rotation-free pair velocity for a sphere's pairs in
    the velocity gradient (``fluid.boundary_gradient``).
    """
    rc2 = r_cut * r_cut
    nx, ny, nz = ncell[0], ncell[1], ncell[2]
    nc = nx * ny * nz
    nt = acc.shape[0]
    for t in prange(nt):
        A = acc[t]
        SF = sf[t]
        SF[:, :] = 0.0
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
                            r2 = rx * rx + ry * ry + rz * rz
                            if r2 < rc2:
                                _fluid_boundary(f, w, kf, kb, rx, ry, rz, r2, n_owned, x, v, kind, body, pd2,
                                                inv_d, taud2, c, hinv, dw_norm, visc, bmvisc, grad_full,
                                                wall_point, wall_normal, wall_vel, ratio_cap, wall_floor, sph,
                                                A, SF)


@njit(cache=True, parallel=True)
def finish_rates(acc, fperm, n_owned, inv_mass, body_force, c, inv_lam, sf, bperm, kind, out, cdot,
                 solid_force):
    """Sum the per-thread pair sums into the acceleration (Eq. 1) and dc/dt (Eq. 5-6) of the owned fluid.

    Fills the zeroed out (n_owned, 3), cdot (no columns without c) and solid_force (the SPH force on
    each owned sphere boundary particle, Eq. 7; no rows without spheres); boundary rows stay zero.
    """
    nf = fperm.shape[0]
    nt = acc.shape[0]
    for kf in prange(nf):
        i = fperm[kf]
        if i >= n_owned:
            continue
        fx = fy = fz = 0.0
        for t in range(nt):
            fx += acc[t, 0, kf]
            fy += acc[t, 1, kf]
            fz += acc[t, 2, kf]
        out[i, 0] = fx * inv_mass + body_force[0]
        out[i, 1] = fy * inv_mass + body_force[1]
        out[i, 2] = fz * inv_mass + body_force[2]
        if c is not None:
            g = np.zeros(9)
            for t in range(nt):
                for m in range(9):
                    g[m] += acc[t, 3 + m, kf]
            conformation_rate(cdot, i, c, g[0], g[1], g[2], g[3], g[4], g[5], g[6], g[7], g[8], inv_lam)
    for kb in range(sf.shape[1]):
        w = bperm[kb]
        if w < n_owned and kind[w] == 2:
            for t in range(nt):
                for m in range(3):
                    solid_force[w, m] += sf[t, kb, m]


@njit(inline="always", cache=True)
def _fluid_boundary(f, w, kf, kb, rx, ry, rz, r2, n_owned, x, v, kind, body, pd2, inv_d, taud2, c, hinv,
                    dw_norm, visc, bmvisc, grad_full, wall_point, wall_normal, wall_vel, ratio_cap,
                    wall_floor, sph, A, SF):
    """One fluid (row f, sorted kf) - boundary (row w, sorted kb) pair, r = x_f - x_w: force and velocity
    gradient on the fluid particle, and the opposite force on a sphere's particle (Eq. 7)."""
    on_sphere = kind[w] == 2
    if f >= n_owned and not (on_sphere and w < n_owned):
        return
    r = np.sqrt(r2)
    ex = rx / r  # e from the boundary particle to the fluid particle
    ey = ry / r
    ez = rz / r
    dw = dw_quintic(r, hinv, dw_norm)
    k = body[w]
    # Morris no-slip: relative velocity u = v_f - v_w(artificial), and q the same without the rigid
    # rotation across the pair (they differ for a rotating sphere only); the boundary takes d_f and the
    # stress of f.
    ux = uy = uz = qx = qy = qz = 0.0
    if on_sphere:
        if sph is not None:
            ux, uy, uz, qx, qy, qz = sphere_relative_velocity(x[f], x[w], v[f], sph[0][k], sph[1][k],
                                                              sph[2][k], sph[3][k], sph[4][k], sph[8][k],
                                                              sph[5][k], sph[6], sph[7])
    elif wall_point is not None:
        ux, uy, uz = wall_relative_velocity(x[f], x[w], v[f], wall_point[k], wall_normal[k], wall_vel[k],
                                            ratio_cap, wall_floor)
        qx, qy, qz = ux, uy, uz
    idf = inv_d[f]
    # Eq. (1), pressure and Hu-Adams viscous terms with d_w := d_f, P_w := P_f
    s = -2.0 * pd2[f] * dw
    if bmvisc is None:
        # (e.u = e.q: the rigid rotation across the pair is normal to e)
        s += visc * 2.0 * idf * idf * (ex * ux + ey * uy + ez * uz) / r * dw
        fx = s * ex
        fy = s * ey
        fz = s * ez
    else:
        # Eq. (1), Morris et al. (1997)'s viscous form (sphve's default here), with d_w := d_f and the
        # rotation-free pair velocity q, so that rigid co-rotation of fluid and sphere is force-free
        mv = bmvisc * 2.0 * idf * idf * dw / r
        fx = s * ex + mv * qx
        fy = s * ey + mv * qy
        fz = s * ez + mv * qz
    if taud2 is not None:
        # Eq. (1), polymer term with tau_w := tau_f
        t0 = 2.0 * taud2[f, 0] * dw
        t1 = 2.0 * taud2[f, 1] * dw
        t2 = 2.0 * taud2[f, 2] * dw
        t3 = 2.0 * taud2[f, 3] * dw
        t4 = 2.0 * taud2[f, 4] * dw
        t5 = 2.0 * taud2[f, 5] * dw
        fx += t0 * ex + t1 * ey + t2 * ez
        fy += t1 * ex + t3 * ey + t4 * ez
        fz += t2 * ex + t4 * ey + t5 * ez
    if on_sphere and w < n_owned:
        if sph is not None:
            # Eq. (7): the sphere particle feels the opposite of the pair force on the fluid particle
            SF[kb, 0] -= fx
            SF[kb, 1] -= fy
            SF[kb, 2] -= fz
    if f >= n_owned:
        return
    A[0, kf] += fx
    A[1, kf] += fy
    A[2, kf] += fz
    if c is not None:
        # Eq. (5) with the artificial velocity and d_w := d_f
        if grad_full:
            _add_gradient(A, kf, -idf * dw, ux, uy, uz, ex, ey, ez)
        else:
            _add_gradient(A, kf, -idf * dw, qx, qy, qz, ex, ey, ez)


@njit(inline="always", cache=True)
def _add_gradient(A, i, g, ux, uy, uz, ex, ey, ez):
    """kappa_i += g u (x) e (row-major 3x3 in rows 3..11 of the pair sums A)."""
    A[3, i] += g * ux * ex
    A[4, i] += g * ux * ey
    A[5, i] += g * ux * ez
    A[6, i] += g * uy * ex
    A[7, i] += g * uy * ey
    A[8, i] += g * uy * ez
    A[9, i] += g * uz * ex
    A[10, i] += g * uz * ey
    A[11, i] += g * uz * ez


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
