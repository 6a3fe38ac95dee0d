"""Lubrication with the spheres' rotation (``lubrication.torques``, issue 29): the tangential resistance acts
on the surface velocities, and as torques.

In the gap of two surfaces (radii a, b, reduced radius a* = ab/(a+b); a wall is b -> infinity) the
tangential log terms come from two lubrication modes (Reynolds' equation in the gap; sphve's derivation,
docs/validation.md): the Couette mode, driven by the slip of the two surfaces at the gap,
    s = P[(U_a - U_b) - l_a Omega_a x e - l_b Omega_b x e],
with stiffness k_s = 2 pi eta a* L, and the pressure mode, driven by the mean surface velocity against the
velocity of the gap's shape,
    v = P[c (U_a - U_b) - (l_a/2) Omega_a x e + (l_b/2) Omega_b x e],   c = (a - b) / (2 (a + b))
(-1/2 for a wall), with k_v = (24 pi / 5) eta a* L; L = ln(cut/s) times the taper (the tangential cut-off's
law, `shortrange.tangential_cutoff`), e from b to a, P = 1 - ee, l_a, l_b the lever arms (a r/(a+b) and
b r/(a+b) for a pair at centre distance r, so a rigid rotation of the pair has no slip and the pair keeps
its angular momentum exactly; a for a wall). The forces and torques are F = -B^T K B Y for Y = (U_a, U_b,
Omega_a, Omega_b): symmetric and dissipative, and they reproduce the logarithmic terms of Jeffrey & Onishi
(1984) Y^A_11, Y^B_11, Y^C_11, Y^C_12 for every radius ratio and of Goldman, Cox & Brenner (1967) F*_t,
T*_t, F*_r, T*_r at a wall (tests/unit/test_spin_lubrication.py). Without rotation the two modes add up to
the translational law g(s) of `shortrange.lubrication_sphere` / `lubrication_wall`, which is how k_s and
k_v are read from g here.

The pair's backward-Euler update is exact for the frozen coefficients: B Y' = (1 + h B M^-1 B^T K)^-1 B Y,
a 2 x 2 solve per pair (the normal mode is independent and keeps `shortrange.pair_update`'s form).
"""

import math

import numpy as np
from numba import njit

#: k_s / (eta a* L) and k_v / (eta a* L) of the Couette and pressure modes
K_SLIP = 2.0 * math.pi
K_PRESSURE = 24.0 * math.pi / 5.0


@njit(inline="always", cache=True)
def mode_stiffness(g, a_star, c):
    """(k_s, k_v) of a pair whose translational tangential resistance is g (<= 0): g = -(k_s + k_v c^2)."""
    eta_l = -g / (a_star * (K_SLIP + K_PRESSURE * c * c))
    return K_SLIP * a_star * eta_l, K_PRESSURE * a_star * eta_l


@njit(inline="always", cache=True)
def spin_update(V, W, a, b, e, fg, inv, geom, h, dvx, out):
    """One pair's backward-Euler update over h with rotation (module docstring): sphere a and partner b (an
    infinite-mass, infinite-inertia partner where inv's b entries are 0; a wall is b = -1 moving at
    ``dvx``, a 3-vector, with no spin), fg = (f, g) the normal and translational tangential resistances,
    inv = (1/m_a, 1/m_b, 1/I_a, 1/I_b), geom = (l_a, l_b, c, a*). Writes the changes of U_a, U_b, Omega_a,
    Omega_b into out (4, 3) without applying them."""
    f, g = fg
    ima, imb, iia, iib = inv
    la, lb, c, a_star = geom
    u = np.empty(3)
    wa = np.empty(3)
    wb = np.zeros(3)
    for m in range(3):
        vb = dvx[m] if b < 0 else V[b, m] + dvx[m]
        u[m] = V[a, m] - vb
        wa[m] = W[a, m]
        if b >= 0:
            wb[m] = W[b, m]
    un = u[0] * e[0] + u[1] * e[1] + u[2] * e[2]
    # Omega x e of each body
    xa = np.array([wa[1] * e[2] - wa[2] * e[1], wa[2] * e[0] - wa[0] * e[2], wa[0] * e[1] - wa[1] * e[0]])
    xb = np.array([wb[1] * e[2] - wb[2] * e[1], wb[2] * e[0] - wb[0] * e[2], wb[0] * e[1] - wb[1] * e[0]])
    slip = np.empty(3)
    press = np.empty(3)
    for m in range(3):
        ut = u[m] - un * e[m]
        slip[m] = ut - la * xa[m] - lb * xb[m]
        press[m] = c * ut - 0.5 * la * xa[m] + 0.5 * lb * xb[m]
    ks, kv = mode_stiffness(g, a_star, c)
    imt = ima + imb
    gss = imt + la * la * iia + lb * lb * iib
    gsv = c * imt + 0.5 * la * la * iia - 0.5 * lb * lb * iib
    gvv = c * c * imt + 0.25 * la * la * iia + 0.25 * lb * lb * iib
    d11 = 1.0 + h * gss * ks
    d22 = 1.0 + h * gvv * kv
    det = d11 * d22 - h * h * gsv * gsv * ks * kv
    A = f * imt * h
    dn = un * A / (1.0 - A)  # the normal mode: u_n' = u_n / (1 - A)
    for m in range(3):
        s_new = (d22 * slip[m] - h * gsv * kv * press[m]) / det
        v_new = (d11 * press[m] - h * gsv * ks * slip[m]) / det
        ps = -ks * s_new
        pv = -kv * v_new
        lin = ps + c * pv
        out[0, m] = h * ima * lin + dn * e[m] * ima / imt
        out[1, m] = -h * imb * lin - dn * e[m] * imb / imt
        out[2, m] = ps + 0.5 * pv  # e x (...) below
        out[3, m] = ps - 0.5 * pv
    ta = np.array([e[1] * out[2, 2] - e[2] * out[2, 1], e[2] * out[2, 0] - e[0] * out[2, 2],
                   e[0] * out[2, 1] - e[1] * out[2, 0]])
    tb = np.array([e[1] * out[3, 2] - e[2] * out[3, 1], e[2] * out[3, 0] - e[0] * out[3, 2],
                   e[0] * out[3, 1] - e[1] * out[3, 0]])
    for m in range(3):
        out[2, m] = -h * iia * la * ta[m]
        out[3, m] = -h * iib * lb * tb[m]


@njit(cache=True)
def pair_arms(radius, pi, pj, gap):
    """(l_a, l_b, c, a*) per sphere pair (i as a): lever arms a r/(a+b), b r/(a+b), the pressure weight
    (a - b)/(2(a + b)) and the reduced radius."""
    n = pi.shape[0]
    out = np.empty((n, 4))
    for t in range(n):
        a, b = radius[pi[t]], radius[pj[t]]
        r = gap[t] + a + b
        out[t, 0] = a * r / (a + b)
        out[t, 1] = b * r / (a + b)
        out[t, 2] = 0.5 * (a - b) / (a + b)
        out[t, 3] = a * b / (a + b)
    return out


@njit(cache=True)
def lubrication_solve_spin(V, W, geo, arms, body, free, control, J):
    """`shortrange.lubrication_solve` with rotation: Gauss-Seidel sweeps of `spin_update` over the sphere
    pairs and sphere-wall pairs, each pair taking back the impulses it gave in the previous sweep, until a
    sweep changes the velocities and the surface speeds a Omega by less than tol of their norm (at least two
    sweeps). ``arms`` (np, 4) from `pair_arms`; body = (mass, inertia, radius); control = (h, tol,
    max_sweeps); J = (J (np, 3): the linear impulse on pi (pj gets -J), JA (np, 3), JB (np, 3): the angular
    impulses on pi and pj). Returns the number of sweeps."""
    pi, pj, e, f, g, dv, ws, we, wf, wg, wv = geo
    mass, inertia, radius = body
    h, tol, max_sweeps = control
    Jl, JA, JB = J
    Jl[:, :] = 0.0
    JA[:, :] = 0.0
    JB[:, :] = 0.0
    nw = ws.shape[0]
    JW = np.zeros((nw, 3))
    JWA = np.zeros((nw, 3))
    d = np.empty((4, 3))
    ev = np.empty(3)
    shift = np.zeros(3)
    prev_v = V.copy()
    prev_w = W.copy()
    n = 0
    while n < max_sweeps:
        n += 1
        for t in range(pi.shape[0]):
            i, j = pi[t], pj[t]
            if not (free[i] or free[j]):
                continue
            # a is the pair's free sphere: i, else j with e and the image velocity reversed
            if free[i]:
                a, b, sign = i, j, 1.0
                la, lb, c = arms[t, 0], arms[t, 1], arms[t, 2]
            else:
                a, b, sign = j, i, -1.0
                la, lb, c = arms[t, 1], arms[t, 0], -arms[t, 2]
            fb = free[b]
            imb = 1.0 / mass[b] if fb else 0.0
            iib = 1.0 / inertia[b] if fb else 0.0
            ja, jb = (JA[t], JB[t]) if sign > 0 else (JB[t], JA[t])
            for m in range(3):
                ev[m] = sign * e[t, m]
                V[a, m] -= sign * Jl[t, m] / mass[a]
                V[b, m] += sign * Jl[t, m] * imb
                W[a, m] -= ja[m] / inertia[a]
                W[b, m] -= jb[m] * iib
            shift[0] = sign * dv[t]
            spin_update(V, W, a, b, ev, (f[t], g[t]), (1.0 / mass[a], imb, 1.0 / inertia[a], iib),
                        (la, lb, c, arms[t, 3]), h, shift, d)
            for m in range(3):
                V[a, m] += d[0, m]
                V[b, m] += d[1, m]
                W[a, m] += d[2, m]
                W[b, m] += d[3, m]
                Jl[t, m] = sign * mass[a] * d[0, m]
                ja[m] = inertia[a] * d[2, m]
                jb[m] = inertia[b] * d[3, m] if fb else 0.0
        for t in range(nw):
            i = ws[t]
            if not free[i]:
                continue
            for m in range(3):
                V[i, m] -= JW[t, m] / mass[i]
                W[i, m] -= JWA[t, m] / inertia[i]
            spin_update(V, W, i, -1, we[t], (wf[t], wg[t]), (1.0 / mass[i], 0.0, 1.0 / inertia[i], 0.0),
                        (radius[i], 0.0, -0.5, radius[i]), h, wv[t], d)
            for m in range(3):
                V[i, m] += d[0, m]
                W[i, m] += d[2, m]
                JW[t, m] = mass[i] * d[0, m]
                JWA[t, m] = inertia[i] * d[2, m]
        change = 0.0
        norm = 0.0
        for r in range(V.shape[0]):
            for m in range(3):
                change += (V[r, m] - prev_v[r, m]) ** 2 + (radius[r] * (W[r, m] - prev_w[r, m])) ** 2
                norm += V[r, m] ** 2 + (radius[r] * W[r, m]) ** 2
                prev_v[r, m] = V[r, m]
                prev_w[r, m] = W[r, m]
        if n >= 2 and change <= tol * tol * max(norm, 1e-300):
            break
    return n


def mode_forces(g, geom, u, wa, wb, e):
    """The force on a and the torques on a and b (three 3-vectors) of the two modes at relative velocity
    u = U_a - U_b and spins wa, wb (the rates `spin_update` integrates; numpy, for checks and diagnostics);
    g and geom as there (a wall: geom (a, 0, -1/2, a), wb = 0)."""
    la, lb, c, a_star = geom
    ks, kv = mode_stiffness(g, a_star, c)
    e = np.asarray(e, dtype=np.float64)
    ut = np.asarray(u, dtype=np.float64) - np.dot(u, e) * e
    xa, xb = np.cross(wa, e), np.cross(wb, e)
    slip = ut - la * xa - lb * xb
    press = c * ut - 0.5 * la * xa + 0.5 * lb * xb
    force = -ks * slip - kv * c * press
    ta = la * np.cross(e, ks * slip + 0.5 * kv * press)
    return force, ta, lb * np.cross(e, ks * slip - 0.5 * kv * press)


def wall_slide_roll(g, spin, eta, torques=True):
    """(F*, T*) of the wall lubrication on a sphere of radius 1 moving along x at U = 1 and turning about y
    at ``spin`` U/a above a floor (normal z), its translational resistance g: F* = -F_x/(6 pi eta a U) (a
    drag) and T* = T_y/(8 pi eta a^2 U), GCB's convention; without ``torques`` the translation-only law
    (no torque, spin ignored). The slide and roll rows' model share (`validation.shortrange_cases`,
    `scripts/studies/lubrication_calibration.py check-roll`)."""
    if not torques:
        return -g / (6 * math.pi * eta), 0.0
    fa, ta, _ = mode_forces(g, (1.0, 0.0, -0.5, 1.0), np.array([1.0, 0.0, 0.0]), np.array([0.0, spin, 0.0]),
                            np.zeros(3), np.array([0.0, 0.0, 1.0]))
    return -fa[0] / (6 * math.pi * eta), ta[1] / (8 * math.pi * eta)
