"""Short-range sphere interactions (paper Sec. II.C): lubrication (Eq. 8) and repulsion (Eq. 9) kernels.

Lubrication is integrated by the semi-implicit pairwise splitting of Bian & Ellero (2014): each close pair's
relative velocity is updated by the exact backward-Euler solution of the two-body problem with the
resistances frozen at the pair's gap, pair after pair (Gauss-Seidel), which conserves the pair's momentum
exactly and never needs a global matrix (physics.md 4.6); the sweeps iterate one backward-Euler step over
the whole interval to convergence (`lubrication_solve`) instead of sub-stepping it.
Formulas: physics.md 4.1-4.4, 5.

The sphere state is replicated on every rank and every kernel here is serial and deterministic, so all
ranks compute bit-identical sphere velocities.
"""

import math
from collections import namedtuple

import numpy as np
from numba import njit

from ..core.geometry import nearest_image

#: Lubrication and repulsion constants (lengths absolute): eta of the lubrication formulas, the normal
#: and tangential cut-offs, the gap floor s_min as a fraction of the pair's mean radius, sphere-wall
#: lubrication on/off; repulsion magnitude F_rep (0: none), tau, cut-off in units of 1/tau, its gap floor
#: (fraction of the radius), sphere-wall repulsion on/off; with ``calibrated`` (lubrication.form) the
#: normal mode takes the effective cut-off sigma(s) of the pair and wall tables (gaps, sigmas) instead of
#: cut_n, tapered to zero between taper0 and taper1 (`sphve.bodies.calibration`), and the tangential mode
#: its sigma_t(s) table (tan_s, tan_sig; calibrated on a sphere sliding along a wall, used for pairs and
#: walls) instead of cut_t where that table is given; ``torques``: the tangential mode on the surface
#: velocities and as torques (`sphve.physics.spin_lubrication`).
ShortRangeCoef = namedtuple("ShortRangeCoef",
                            "eta cut_n cut_t s_min lub_walls rep_force tau rep_cut rep_s_min rep_walls "
                            "calibrated pair_s pair_sig wall_s wall_sig taper0 taper1 tan_s tan_sig torques",
                            defaults=(False, np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0), 0.0, 0.0,
                                      np.zeros(0), np.zeros(0), False))
#: Sphere centres (at the positions the kernel looks at), radii, the box for minimum images, and under
#: Lees-Edwards shear the x offset and x velocity jump of the images one box up z (else 0, 0).
Bodies = namedtuple("Bodies", "centre radius box_length periodic offset jump")
#: Close sphere pairs (pi < pj) and sphere-wall-plane pairs (ws, ww) from `close_pairs` and `wall_pairs`.
Pairs = namedtuple("Pairs", "pi pj ws ww")
#: Wall planes: a point of each and the unit normal into the fluid (rows as in `model.WallTable`).
Planes = namedtuple("Planes", "point normal")


@njit(cache=True)
def close_pairs(centre, radius, box_length, periodic, offset, reach):
    """Sphere pairs (i < j, lexicographic order) whose surface gap is below ``reach``, with a cell list of
    the centres (cells at least 2 a_max + reach wide), so 10^4 spheres stay cheap. Across a Lees-Edwards z
    boundary (``offset`` along x) the x cells searched are shifted by the offset, one more of them.
    Returns (i, j) arrays."""
    n = centre.shape[0]
    if n < 2:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    width = 2.0 * radius.max() + reach
    ncell = np.empty(3, np.int64)
    lo = np.empty(3)
    size = np.empty(3)
    for k in range(3):
        lo[k] = centre[:, k].min()
        span = centre[:, k].max() - lo[k]
        if periodic[k]:
            lo[k] = 0.0
            span = box_length[k]
        ncell[k] = max(1, int(span / width))
        size[k] = max(span / ncell[k], 1e-300)
    cell = np.empty(n, np.int64)
    for i in range(n):
        c = 0
        for k in range(3):
            q = int((centre[i, k] - lo[k]) / size[k])
            q = min(max(q, 0), ncell[k] - 1)
            c = c * ncell[k] + q
        cell[i] = c
    order = np.argsort(cell, kind="mergesort")
    nc = ncell[0] * ncell[1] * ncell[2]
    start = np.zeros(nc + 1, np.int64)
    for i in range(n):
        start[cell[i] + 1] += 1
    for c in range(nc):
        start[c + 1] += start[c]
    cap = 16 * n + 16
    pi = np.empty(cap, np.int64)
    pj = np.empty(cap, np.int64)
    m = 0
    for i in range(n):
        c = cell[i]
        cz = c % ncell[2]
        cy = (c // ncell[2]) % ncell[1]
        cx = c // (ncell[1] * ncell[2])
        for oz in range(-1, 2):
            # the cells across a sheared z boundary hold partners whose images slide by -+offset along x
            zx = cx
            nox = 2
            if offset != 0.0 and (cz + oz < 0 or cz + oz >= ncell[2]):
                up = -1.0 if cz + oz < 0 else 1.0
                zx = int(np.floor(cx - up * offset / size[0]))
                nox = 3
            for ox in range(-1, nox):
                for oy in range(-1, 2):
                    qx, qy, qz = zx + ox, cy + oy, cz + oz
                    ok = True
                    for k, q in ((0, qx), (1, qy), (2, qz)):
                        if q < 0 or q >= ncell[k]:
                            if not periodic[k]:
                                ok = False
                    if not ok:
                        continue
                    qx %= ncell[0]
                    qy %= ncell[1]
                    qz %= ncell[2]
                    q = (qx * ncell[1] + qy) * ncell[2] + qz
                    for t in range(start[q], start[q + 1]):
                        j = order[t]
                        if j <= i:
                            continue
                        d, _ = nearest_image(centre[i] - centre[j], box_length, periodic, offset)
                        gap = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - radius[i] - radius[j]
                        if gap < reach:
                            if m == cap:
                                cap *= 2
                                pi = np.concatenate((pi, np.empty(cap - m, np.int64)))
                                pj = np.concatenate((pj, np.empty(cap - m, np.int64)))
                            pi[m] = i
                            pj[m] = j
                            m += 1
    pi, pj = pi[:m], pj[:m]
    key = np.argsort(pi * n + pj)  # periodic cells of 1-2 cells may list a pair twice: keep one
    pi, pj = pi[key], pj[key]
    keep = np.ones(m, np.bool_)
    for t in range(1, m):
        if pi[t] == pi[t - 1] and pj[t] == pj[t - 1]:
            keep[t] = False
    return pi[keep], pj[keep]


@njit(cache=True)
def wall_pairs(centre, radius, point, normal, reach):
    """Sphere-wall-plane pairs (sphere, plane) with a surface gap below ``reach``, sphere-major order."""
    n, m = centre.shape[0], point.shape[0]
    out_s = np.empty(n * m, np.int64)
    out_w = np.empty(n * m, np.int64)
    c = 0
    for i in range(n):
        for w in range(m):
            gap = ((centre[i, 0] - point[w, 0]) * normal[w, 0] + (centre[i, 1] - point[w, 1]) * normal[w, 1]
                   + (centre[i, 2] - point[w, 2]) * normal[w, 2]) - radius[i]
            if gap < reach:
                out_s[c] = i
                out_w[c] = w
                c += 1
    return out_s[:c], out_w[:c]


@njit(inline="always", cache=True)
def effective_cutoff(s, gaps, sigmas):
    """sigma(s) of a calibrated table: linear in s between its gaps, the first sigma below them (a constant
    shift where SPH no longer resolves the gap), s itself above them (no correction)."""
    n = gaps.shape[0]
    if s <= gaps[0]:
        return sigmas[0]
    if s >= gaps[n - 1]:
        return s
    j = np.searchsorted(gaps, s)  # gaps[j - 1] < s <= gaps[j]
    w = (s - gaps[j - 1]) / (gaps[j] - gaps[j - 1])
    return max(sigmas[j - 1] + w * (sigmas[j] - sigmas[j - 1]), s)


@njit(inline="always", cache=True)
def taper(s, s0, s1):
    """1 below s0, 0 above s1, a smoothstep between (the calibrated correction's fade-out)."""
    if s <= s0:
        return 1.0
    if s >= s1:
        return 0.0
    x = (s1 - s) / (s1 - s0)
    return x * x * (3.0 - 2.0 * x)


@njit(inline="always", cache=True)
def normal_cutoff(s, k, wall):
    """The normal mode's cut-off at gap s and its weight: (cut_n, 1) for the shifted law, (sigma(s), taper(s))
    for the calibrated one (pair or ``wall`` table)."""
    if not k.calibrated:
        return k.cut_n, 1.0
    if wall:
        return effective_cutoff(s, k.wall_s, k.wall_sig), taper(s, k.taper0, k.taper1)
    return effective_cutoff(s, k.pair_s, k.pair_sig), taper(s, k.taper0, k.taper1)


@njit(inline="always", cache=True)
def tangential_cutoff(s, k):
    """The tangential mode's cut-off at gap s and its weight: (cut_t, 1), or with a calibrated tangential
    table (sigma_t(s), taper(s))."""
    if not k.calibrated or k.tan_s.shape[0] == 0:
        return k.cut_t, 1.0
    return effective_cutoff(s, k.tan_s, k.tan_sig), taper(s, k.taper0, k.taper1)


@njit(inline="always", cache=True)
def lubrication_sphere(s, a, b, k):
    """Normal and tangential resistances f(s), g(s) <= 0 of two spheres of radii a, b at gap s (Eq. 8,
    Jeffrey & Onishi / Kim & Karrila leading terms, physics.md 4.1), each shifted to zero at its cut-off
    (at the calibrated sigma(s) and sigma_t(s), tapered, with ``k.calibrated``)."""
    s = max(s, k.s_min * 0.5 * (a + b))
    f = 0.0
    g = 0.0
    cut, weight = normal_cutoff(s, k, False)
    if s < cut and weight > 0.0:
        lead = (a * b / (a + b)) ** 2
        clog = a * b * (a * a + 7.0 * a * b + b * b) / (5.0 * (a + b) ** 3)
        f = -6.0 * math.pi * k.eta * weight * (lead * (1.0 / s - 1.0 / cut) + clog * math.log(cut / s))
    cut, weight = tangential_cutoff(s, k)
    if s < cut and weight > 0.0:
        ct = 4.0 * a * b * (2.0 * a * a + a * b + 2.0 * b * b) / (15.0 * (a + b) ** 3)
        g = -6.0 * math.pi * k.eta * weight * ct * math.log(cut / s)
    return f, g


@njit(inline="always", cache=True)
def lubrication_wall(s, a, k):
    """f(s), g(s) of a sphere of radius a at gap s from a plane wall (Brenner/Cox normal resistance, the
    log tangential term; physics.md 4.4), each shifted to zero at its cut-off (the normal one as in
    `lubrication_sphere`)."""
    s = max(s, k.s_min * a)
    f = 0.0
    g = 0.0
    cut, weight = normal_cutoff(s, k, True)
    if s < cut and weight > 0.0:
        f = -6.0 * math.pi * k.eta * a * weight * (a * (1.0 / s - 1.0 / cut) + 0.2 * math.log(cut / s))
    cut, weight = tangential_cutoff(s, k)
    if s < cut and weight > 0.0:
        g = -6.0 * math.pi * k.eta * a * weight * (8.0 / 15.0) * math.log(cut / s)
    return f, g


@njit(inline="always", cache=True)
def repulsion(s, a, k):
    """Magnitude of the repulsion of Eq. 9, F_rep tau e^{-tau s}/(1 - e^{-tau s}), shifted to zero at
    s = rep_cut/tau and zero beyond; s clipped at rep_s_min a (physics.md 5)."""
    cut = k.rep_cut / k.tau
    if s >= cut:
        return 0.0
    s = max(s, k.rep_s_min * a)
    e = math.exp(-k.tau * s)
    e5 = math.exp(-k.rep_cut)
    return k.rep_force * k.tau * (e / (1.0 - e) - e5 / (1.0 - e5))


@njit(inline="always", cache=True)
def pair_update(V, i, j, e, f, g, mi, mj, free_j, h, dvx):
    """Backward-Euler pair update of the relative velocity under F = f (u.e) e + g (1 - ee) u over h, exact
    for the frozen coefficients; momentum conserved (physics.md 4.6). A non-free partner j (fixed,
    prescribed) has infinite mass and keeps its velocity. The partner is j's image moving dvx faster
    along x (a Lees-Edwards image; 0 otherwise)."""
    mu = 1.0 / mi + (1.0 / mj if free_j else 0.0)
    A = f * mu * h
    B = g * mu * h
    ux = V[i, 0] - V[j, 0] - dvx
    uy = V[i, 1] - V[j, 1]
    uz = V[i, 2] - V[j, 2]
    un = ux * e[0] + uy * e[1] + uz * e[2]
    c = (A - B) / (1.0 - A) * un
    s = 1.0 / (1.0 - B)
    nx = (ux + c * e[0]) * s
    ny = (uy + c * e[1]) * s
    nz = (uz + c * e[2]) * s
    if free_j:
        tot = mi + mj
        for m, u in ((0, nx), (1, ny), (2, nz)):
            shift = dvx if m == 0 else 0.0
            vj = (mi * (V[i, m] - u) + mj * (V[j, m] + shift)) / tot  # the image's new velocity
            V[j, m] = vj - shift
            V[i, m] = u + vj
    else:
        V[i, 0] = nx + V[j, 0] + dvx
        V[i, 1] = ny + V[j, 1]
        V[i, 2] = nz + V[j, 2]


@njit(cache=True)
def lubrication_solve(V, geo, mass, free, h, tol, max_sweeps, J):
    """Backward Euler over h for all close pairs at once, by Gauss-Seidel sweeps over the pairs (sphve's
    form of physics.md 4.6): each pair takes back the impulse it gave in the previous sweep and applies its
    exact two-body backward-Euler update again from there, so the sweeps converge to the global implicit
    solution, every sweep conserves momentum exactly, and one isolated pair is exact after one sweep.
    (physics.md's sweeps with sub-steps h/N tend instead to the exponential decay of the unforced pair,
    which, split from the kicks, loses the terminal velocity: docs/validation.md.)

    ``geo`` = (pi, pj, e (np, 3), f, g, dv, wall_s, wall_e (nw, 3), wall_f, wall_g, wall_v (nw, 3)) at
    frozen positions (dv: the x velocity of j's image relative to j, Lees-Edwards); a wall is an
    infinite-mass partner moving at wall_v; only free spheres change velocity.
    Stops when a sweep changes the velocities by less than tol of their norm (at least two sweeps, at most
    max_sweeps); returns the number of sweeps. J (np, 3) receives each pair's impulse on its sphere i
    (j gets -J; the contact virial of `physics.stress`).
    """
    pi, pj, e, f, g, dv, ws, we, wf, wg, wv = geo
    J[:, :] = 0.0  # impulse on the pair's updated sphere a (its partner b gets -J)
    JW = np.zeros((ws.shape[0], 3))
    before = np.empty(3)
    prev = V.copy()
    n = 0
    while n < max_sweeps:
        n += 1
        for t in range(pi.shape[0]):
            i, j = pi[t], pj[t]
            if free[i]:
                a, b, sign, fb = i, j, 1.0, free[j]
            elif free[j]:
                a, b, sign, fb = j, i, -1.0, False
            else:
                continue
            for m in range(3):
                V[a, m] -= J[t, m] / mass[a]
                if fb:
                    V[b, m] += J[t, m] / mass[b]
                before[m] = V[a, m]
            pair_update(V, a, b, sign * e[t], f[t], g[t], mass[a], mass[b], fb, h, sign * dv[t])
            for m in range(3):
                J[t, m] = mass[a] * (V[a, m] - before[m])
        for t in range(ws.shape[0]):
            i = ws[t]
            if free[i]:
                for m in range(3):
                    V[i, m] -= JW[t, m] / mass[i]
                    before[m] = V[i, m]
                _wall_update(V, i, we[t], wf[t], wg[t], 1.0 / mass[i], wv[t], h)
                for m in range(3):
                    JW[t, m] = mass[i] * (V[i, m] - before[m])
        change = 0.0
        norm = 0.0
        for r in range(V.shape[0]):
            for m in range(3):
                change += (V[r, m] - prev[r, m]) ** 2
                norm += V[r, m] ** 2
                prev[r, m] = V[r, m]
        if n >= 2 and change <= tol * tol * max(norm, 1e-300):
            break
    for t in range(pi.shape[0]):  # J as the impulse on i
        if not free[pi[t]]:
            for m in range(3):
                J[t, m] = -J[t, m]
    return n


@njit(inline="always", cache=True)
def _wall_update(V, i, e, f, g, inv_m, vw, h):
    """The pair update with a wall as the infinite-mass partner moving at vw."""
    A = f * inv_m * h
    B = g * inv_m * h
    ux = V[i, 0] - vw[0]
    uy = V[i, 1] - vw[1]
    uz = V[i, 2] - vw[2]
    un = ux * e[0] + uy * e[1] + uz * e[2]
    c = (A - B) / (1.0 - A) * un
    s = 1.0 / (1.0 - B)
    V[i, 0] = (ux + c * e[0]) * s + vw[0]
    V[i, 1] = (uy + c * e[1]) * s + vw[1]
    V[i, 2] = (uz + c * e[2]) * s + vw[2]


#: The gap, as a fraction of s_min, at which the approach of a lubricated pair stops (`approach_limit`)
STOP_FRACTION = 0.5


@njit(inline="always", cache=True)
def _limit_approach(V, i, v_partner, e, room, wi, dt):
    """Slow body i's approach to a partner moving at v_partner along e (from the partner to i) to half of
    ``room`` per dt; i takes the share wi of the change, the caller gives the partner the rest (a wall or a
    fixed body takes none). Returns the change of the relative normal speed (0 if none was needed)."""
    un = ((V[i, 0] - v_partner[0]) * e[0] + (V[i, 1] - v_partner[1]) * e[1]
          + (V[i, 2] - v_partner[2]) * e[2])
    lim = -0.5 * max(room, 0.0) / dt
    if un >= lim:
        return 0.0
    du = lim - un
    for m in range(3):
        V[i, m] += wi * du * e[m]
    return du


@njit(cache=True)
def approach_limit(V, geo, gap, wgap, mass, free, k, radius, dt):
    """Positivity of the gaps (sphve's safeguard, not in the paper): a lubricated pair may close at most half
    of its distance to s_stop = STOP_FRACTION s_min in a drift of dt, so the gap tends to s_stop and never
    reaches 0. The resistance is clipped at s_min (physics.md 4.2), so below it nothing else would stop a
    pair pushed together; above it the unclipped law closes a gap by a factor e^(-F dt/A) per step and the
    limit is not reached for F dt/A < ln 2 (docs/validation.md). Momentum is kept (the shares go by mass).
    Returns the number of limited pairs."""
    pi, pj, e, f, g, dv, ws, we, wf, wg, wv = geo
    n = 0
    partner = np.empty(3)
    for t in range(pi.shape[0]):
        i, j = pi[t], pj[t]
        if not (free[i] or free[j]):
            continue
        wi = 1.0 if not free[j] else (0.0 if not free[i] else mass[j] / (mass[i] + mass[j]))
        room = gap[t] - STOP_FRACTION * k.s_min * 0.5 * (radius[i] + radius[j])
        for m in range(3):
            partner[m] = V[j, m]
        partner[0] += dv[t]  # j's (Lees-Edwards) image
        du = _limit_approach(V, i, partner, e[t], room, wi, dt)
        if du > 0.0:
            for m in range(3):
                V[j, m] -= (1.0 - wi) * du * e[t, m]
            n += 1
    if k.lub_walls:
        for t in range(ws.shape[0]):
            i = ws[t]
            if free[i]:
                room = wgap[t] - STOP_FRACTION * k.s_min * radius[i]
                n += _limit_approach(V, i, wv[t], we[t], room, 1.0, dt) > 0.0
    return n


@njit(cache=True)
def lubrication_geometry(bodies, pairs, planes, k):
    """Unit vectors e_ij (from j to i, minimum image), gaps and resistances f, g of every sphere pair and
    sphere-wall pair at the current positions, and dv, the x velocity of j's image relative to j
    (Lees-Edwards; 0 otherwise); returns (e, f, g, s, dv, we, wf, wg, wgap)."""
    centre, radius, box_length, periodic, offset, jump = bodies
    pi, pj, ws, ww = pairs
    point, normal = planes
    n_p = pi.shape[0]
    e = np.zeros((n_p, 3))
    f = np.zeros(n_p)
    g = np.zeros(n_p)
    gap = np.zeros(n_p)
    dv = np.zeros(n_p)
    for t in range(n_p):
        i, j = pi[t], pj[t]
        d, up = nearest_image(centre[i] - centre[j], box_length, periodic, offset)
        dv[t] = up * jump
        r = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        e[t] = d / r
        gap[t] = r - radius[i] - radius[j]
        f[t], g[t] = lubrication_sphere(gap[t], radius[i], radius[j], k)
    n_w = ws.shape[0]
    we = np.zeros((n_w, 3))
    wf = np.zeros(n_w)
    wg = np.zeros(n_w)
    wgap = np.zeros(n_w)
    for t in range(n_w):
        i, w = ws[t], ww[t]
        we[t] = normal[w]
        wgap[t] = ((centre[i, 0] - point[w, 0]) * normal[w, 0] + (centre[i, 1] - point[w, 1]) * normal[w, 1]
                   + (centre[i, 2] - point[w, 2]) * normal[w, 2]) - radius[i]
        if k.lub_walls:
            wf[t], wg[t] = lubrication_wall(wgap[t], radius[i], k)
    return e, f, g, gap, dv, we, wf, wg, wgap


@njit(cache=True)
def repulsion_forces(bodies, pairs, planes, k, out):
    """Repulsion (Eq. 9) on every sphere from its close spheres and, with rep_walls, the walls; fills out
    (n, 3) (zeroed here); equal and opposite between spheres. Returns the smallest gap seen."""
    centre, radius, box_length, periodic, offset, _ = bodies
    pi, pj, ws, ww = pairs
    point, normal = planes
    out[:, :] = 0.0
    smallest = np.inf
    for t in range(pi.shape[0]):
        i, j = pi[t], pj[t]
        d, _ = nearest_image(centre[i] - centre[j], box_length, periodic, offset)
        r = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        s = r - radius[i] - radius[j]
        smallest = min(smallest, s)
        fr = repulsion(s, 0.5 * (radius[i] + radius[j]), k) / r
        for m in range(3):
            out[i, m] += fr * d[m]
            out[j, m] -= fr * d[m]
    for t in range(ws.shape[0]):
        i, w = ws[t], ww[t]
        s = ((centre[i, 0] - point[w, 0]) * normal[w, 0] + (centre[i, 1] - point[w, 1]) * normal[w, 1]
             + (centre[i, 2] - point[w, 2]) * normal[w, 2]) - radius[i]
        smallest = min(smallest, s)
        if k.rep_walls:
            fr = repulsion(s, radius[i], k)
            for m in range(3):
                out[i, m] += fr * normal[w, m]
    return smallest


@njit(cache=True)
def repulsion_stiffness(bodies, pairs, planes, k, mass):
    """The largest sqrt(|dF/ds| mu) over the close pairs (the fastest repulsion oscillation), from a
    centred difference of Eq. 9 at each gap; sets the repulsion sub-step."""
    centre, radius, box_length, periodic, offset, _ = bodies
    pi, pj, ws, ww = pairs
    point, normal = planes
    worst = 0.0
    for t in range(pi.shape[0]):
        i, j = pi[t], pj[t]
        d, _ = nearest_image(centre[i] - centre[j], box_length, periodic, offset)
        s = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - radius[i] - radius[j]
        a = 0.5 * (radius[i] + radius[j])
        ds = max(1e-3 * max(s, k.rep_s_min * a), 1e-12)
        stiff = abs(repulsion(s - ds, a, k) - repulsion(s + ds, a, k)) / (2 * ds)
        worst = max(worst, math.sqrt(stiff * (1.0 / mass[i] + 1.0 / mass[j])))
    if k.rep_walls:
        for t in range(ws.shape[0]):
            i, w = ws[t], ww[t]
            s = ((centre[i, 0] - point[w, 0]) * normal[w, 0] + (centre[i, 1] - point[w, 1]) * normal[w, 1]
                 + (centre[i, 2] - point[w, 2]) * normal[w, 2]) - radius[i]
            ds = max(1e-3 * max(s, k.rep_s_min * radius[i]), 1e-12)
            stiff = abs(repulsion(s - ds, radius[i], k) - repulsion(s + ds, radius[i], k)) / (2 * ds)
            worst = max(worst, math.sqrt(stiff / mass[i]))
    return worst


@njit(cache=True)
def repulsion_virial(bodies, pairs, k, out):
    """sum over the close sphere pairs of r_ij (x) F_ij, the repulsion of Eq. 9 on i from j's nearest
    (Lees-Edwards) image, into out (3, 3) (zeroed here): the repulsion's share of the pair virial."""
    centre, radius, box_length, periodic, offset, _ = bodies
    out[:, :] = 0.0
    for t in range(pairs.pi.shape[0]):
        i, j = pairs.pi[t], pairs.pj[t]
        d, _ = nearest_image(centre[i] - centre[j], box_length, periodic, offset)
        r = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        fr = repulsion(r - radius[i] - radius[j], 0.5 * (radius[i] + radius[j]), k) / r
        for a in range(3):
            for b in range(3):
                out[a, b] += d[a] * fr * d[b]
