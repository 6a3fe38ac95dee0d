"""Fluid rates: acceleration (paper Eq. 1) and conformation rate (Eq. 5-6) from the fluid-fluid pair pass.

The terms of Eq. 1 and the velocity gradient of Eq. 5 share every pair's distance, unit vector and
W', so one loop evaluates them all, each through its function in `terms`. Fluid-fluid pairs run in a
vectorised loop over the z-sorted column ranges of `neighbours` (each unordered pair once, Newton's
third law); pairs with a wall or sphere boundary particle run in `boundary`. Optional inputs are
``None`` in scenes that lack them; numba prunes those branches at compile time, so a Newtonian scene
compiles a variant with no conformation work.
"""

from collections import namedtuple

import numpy as np
from numba import njit, prange

from ..core.kernel import dw_spline
from ..core.neighbours import home_segments, new_segments, segment_range
from ..core.state import SPHERE
from . import equations

#: Row length of the per-home-cell scatter buffer of `fluid_pairs`. A compile-time constant, so LLVM
#: can prove the buffer's rows disjoint and vectorise the pair loop; segments beyond it start a new
#: group (a handful of particles per cell, ~13 columns of ~40 candidates: ~500 per home cell).
BUF = 1032

#: Per-sorted-fluid-particle inputs of `fluid_pairs`: velocity, P/d^2, 1/d^2, 1/d.
FluidInputs = namedtuple("FluidInputs", "us vs ws pd2 id2 idd")
#: Per-particle (owned + ghost rows) stress factors: P/d^2 and 1/d (Eq. 3-4).
Factors = namedtuple("Factors", "pd2 inv_d")
#: What `finish_rates` adds to the pair sums: 1/m, the body force, 1/lambda.
FinishCoef = namedtuple("FinishCoef", "inv_mass body_force inv_lam")


def check_buffer(table):
    """Raise if a column of 2k+1 cells holds more particles than the scatter buffer of `fluid_pairs`."""
    counts = np.diff(table.start).reshape(tuple(table.ncell))
    run = np.cumsum(np.pad(counts, ((0, 0), (0, 0), (1, 0))), axis=2)
    w = min(2 * table.k + 1, int(table.ncell[2]))
    longest = int((run[:, :, w:] - run[:, :, :-w]).max()) if counts.size else 0
    if longest > BUF:
        raise RuntimeError(f"a cell column holds {longest} particles, more than the pair buffer ({BUF}): "
                           "the particles have clustered far beyond SPH densities")


@njit(cache=True, parallel=True, fastmath=True)
def fluid_pairs(table, pos, inp, S, coef, mvisc, acc):
    """Fluid-fluid pair forces (Eq. 1) and velocity-gradient sums (Eq. 5) of the sorted particles.

    ``table`` is the `neighbours.CellTable`, ``pos`` the sorted `Positions`, ``inp`` the sorted
    `FluidInputs` and, with a polymer, S = tau/d^2 as six rows (xx, xy, xz, yy, yz, zz). ``coef`` is the
    `model.PairCoef`; mvisc is None (the paper's Hu-Adams term) or eta_s of Morris's form, which then
    replaces it. Fills the per-thread sums acc (nt, 3 or 12, n): force (times the mass) and, with a
    polymer, kappa (row-major 3x3). The partner's share of each pair goes to a small buffer that is added
    to the sums once per home cell, so the inner loop stores to one array only; it is branch-free (W' = 0
    beyond r_cut through the clamps) and vectorises. The caller checks the buffer (`check_buffer`).
    """
    xs, ys, zs = pos.xs, pos.ys, pos.zs
    us, vs, ws, pd2, id2, idd = inp.us, inp.vs, inp.ws, inp.pd2, inp.id2, inp.idd
    hinv, dw_norm, visc = coef.hinv, coef.dw_norm, coef.visc
    rc2 = coef.r_cut * coef.r_cut
    nt, na = acc.shape[0], acc.shape[1]
    start, home = table.start, table.home
    nh = home.shape[0]
    for t in prange(nt):
        A = acc[t]
        for row in range(na):  # each thread zeroes its own sums (first touch in the thread)
            A[row, :] = 0.0
        buf = np.zeros(12 * BUF)
        seg = new_segments(table.k)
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
                            sc = equations.pressure(pi, pd2[j])  # Eq. (1), pressure
                            if mvisc is None:  # Eq. (1), viscous: the paper's Hu-Adams term
                                sc += equations.hu_adams(visc, ii2, id2[j], rx, ry, rz, vx, vy, vz,
                                                     rinv * rinv)
                                ffx = sc * gx
                                ffy = sc * gy
                                ffz = sc * gz
                            else:  # Eq. (1), viscous in Morris et al. (1997)'s form (an option)
                                mv = equations.morris(mvisc, ii2, id2[j], fw)
                                ffx = sc * gx + mv * vx
                                ffy = sc * gy + mv * vy
                                ffz = sc * gz + mv * vz
                            if S is not None:  # Eq. (1), polymer
                                px, py, pz = equations.polymer(s0 + S[0, j], s1 + S[1, j], s2 + S[2, j],
                                                           s3 + S[3, j], s4 + S[4, j], s5 + S[5, j],
                                                           gx, gy, gz)
                                ffx += px
                                ffy += py
                                ffz += pz
                            fx += ffx
                            fy += ffy
                            fz += ffz
                            buf[q] -= ffx
                            buf[r1 + q] -= ffy
                            buf[r2_ + q] -= ffz
                            if S is not None:
                                # Eq. (5), velocity gradient: kappa_i = -sum_j (1/d_j) v_ij (x) W' e_ij
                                o0, o1, o2, o3, o4, o5, o6, o7, o8 = equations.gradient(vx, vy, vz, gx, gy,
                                                                                    gz)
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
def sorted_inputs(perm, v, fac, taud2, out, S):
    """Gather the inputs of `fluid_pairs` into sorted order from the per-row v and `Factors`: ``out``
    (6, n) gets the rows of `FluidInputs` (u, v, w, P/d^2, 1/d^2, 1/d), S = tau/d^2 as six rows from taud2
    (with a polymer). Outputs are plain array arguments in every kernel: numba can lose writes made inside a
    prange through arrays held in a named tuple (numba issues 5872, 7135; seen here with 4+ fields;
    tests/unit/test_rates_bruteforce.py catches it)."""
    pd2, inv_d = fac.pd2, fac.inv_d
    for k in prange(perm.shape[0]):
        i = perm[k]
        out[0, k] = v[i, 0]
        out[1, k] = v[i, 1]
        out[2, k] = v[i, 2]
        out[3, k] = pd2[i]
        out[4, k] = inv_d[i] * inv_d[i]
        out[5, k] = inv_d[i]
        if S is not None:
            for m in range(6):
                S[m, k] = taud2[i, m]


@njit(cache=True)
def take_ghost_sums(sums, where, start, count):
    """The pair sums (over threads) of the rows [start, start + count) at sorted fluid index where[row] (zero
    for a row without one), as (count, na); those sums are zeroed: under the owned-ghost rule
    (`core.pair_rule`) a ghost row's sums are shares its owner lacks, sent home by `Halo.put_with`."""
    nt, na = sums.shape[0], sums.shape[1]
    out = np.zeros((count, na))
    for r in range(count):
        kf = where[start + r]
        if kf < 0:
            continue
        for m in range(na):
            s = 0.0
            for t in range(nt):
                s += sums[t, m, kf]
                sums[t, m, kf] = 0.0
            out[r, m] = s
    return out


@njit(cache=True)
def add_sums(sums, where, rows, values):
    """sums[0, :, where[row]] += values of each row (the shares sent home; rows may repeat across calls)."""
    na = sums.shape[1]
    for r in range(rows.shape[0]):
        kf = where[rows[r]]
        if kf >= 0:
            for m in range(na):
                sums[0, m, kf] += values[r, m]


@njit(cache=True, parallel=True)
def finish_rates(sums, fperm, n_owned, fin, c, acc, cdot):
    """Sum the per-thread pair sums into the acceleration (Eq. 1) and dc/dt (Eq. 5-6) of the owned fluid.

    Fills the zeroed acc (n_owned, 3) and cdot (no columns without c); boundary rows stay zero. ``fin`` is
    the `FinishCoef`.
    """
    nf = fperm.shape[0]
    nt = sums.shape[0]
    inv_mass, g, inv_lam = fin.inv_mass, fin.body_force, fin.inv_lam
    for kf in prange(nf):
        i = fperm[kf]
        if i >= n_owned:
            continue
        fx = fy = fz = 0.0
        for t in range(nt):
            fx += sums[t, 0, kf]
            fy += sums[t, 1, kf]
            fz += sums[t, 2, kf]
        acc[i, 0] = fx * inv_mass + g[0]
        acc[i, 1] = fy * inv_mass + g[1]
        acc[i, 2] = fz * inv_mass + g[2]
        if c is not None:
            k = np.zeros(9)
            for t in range(nt):
                for m in range(9):
                    k[m] += sums[t, 3 + m, kf]
            conformation_rate(cdot, i, c, k, inv_lam)


@njit(cache=True)
def solid_forces(sf, bperm, n_owned, kind, out):
    """Sum the per-thread reactions on the sorted boundary particles into the SPH force on each owned
    sphere particle (Eq. 7), rows of ``out`` (n_owned, 3 or 6: with the torque-arm moments of
    `boundary.boundary_pairs`), zeroed by the caller."""
    nt = sf.shape[0]
    nm = out.shape[1]
    for kb in range(sf.shape[1]):
        w = bperm[kb]
        if w < n_owned and kind[w] == SPHERE:
            for t in range(nt):
                for m in range(nm):
                    out[w, m] += sf[t, kb, m]


@njit(inline="always", cache=True)
def conformation_rate(cdot, i, c, k, inv_lam):
    """Oldroyd-B: dc/dt = kappa.c + c.kappa^T + (1 - c)/lambda (paper Eq. 5); k is kappa row-major."""
    cxx, cxy, cxz, cyy, cyz, czz = c[i, 0], c[i, 1], c[i, 2], c[i, 3], c[i, 4], c[i, 5]
    k00, k01, k02, k10, k11, k12, k20, k21, k22 = k[0], k[1], k[2], k[3], k[4], k[5], k[6], k[7], k[8]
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
