"""Global diagnostics of the per-body writer, one pass each over this rank's rows (reduced by the caller)."""

import math
from collections import namedtuple

import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True)
def kinetic_energy(v, mass, select):
    """sum over the rows with ``select`` of m |v|^2 / 2 (the fluid's kinetic energy)."""
    total = 0.0
    for i in prange(v.shape[0]):
        if select[i]:
            total += 0.5 * mass * (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2])
    return total


@njit(cache=True, parallel=True)
def max_density_error(d, mass, rho_ref, select):
    """max over the rows with ``select`` of |m d - rho_ref| / rho_ref (summation density, Eq. 2)."""
    worst = 0.0
    for i in prange(d.shape[0]):
        if select[i]:
            worst = max(worst, abs(mass * d[i] - rho_ref) / rho_ref)
    return worst


@njit(inline="always", cache=True)
def sym3_min_eigenvalue(a, b, c, d, e, f):
    """Smallest eigenvalue of the symmetric matrix [[a, b, c], [b, d, e], [c, e, f]] (trigonometric
    closed form of the characteristic cubic, exact to rounding)."""
    p1 = b * b + c * c + e * e
    q = (a + d + f) / 3.0
    if p1 == 0.0:
        return min(a, min(d, f))
    p2 = (a - q) ** 2 + (d - q) ** 2 + (f - q) ** 2 + 2.0 * p1
    p = math.sqrt(p2 / 6.0)
    inv = 1.0 / p
    b11, b22, b33 = (a - q) * inv, (d - q) * inv, (f - q) * inv
    b12, b13, b23 = b * inv, c * inv, e * inv
    det = b11 * (b22 * b33 - b23 * b23) - b12 * (b12 * b33 - b23 * b13) + b13 * (b12 * b23 - b22 * b13)
    r = max(-1.0, min(1.0, 0.5 * det))
    phi = math.acos(r) / 3.0
    return q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)


@njit(cache=True, parallel=True)
def min_conformation_eigenvalue(c, select):
    """Smallest eigenvalue of the conformation tensors (xx, xy, xz, yy, yz, zz) of the selected rows: it
    must stay > 0 (c is symmetric positive definite for Oldroyd-B)."""
    worst = np.inf
    for i in prange(c.shape[0]):
        if select[i]:
            worst = min(worst, sym3_min_eigenvalue(c[i, 0], c[i, 1], c[i, 2], c[i, 3], c[i, 4], c[i, 5]))
    return worst


#: The per-particle guards of `guard_scan`, in the order of its outputs.
SCAN = ("non-finite", "conformation", "density", "wall", "mach")


#: The scales of `guard_scan`: the fluid's kind code, the particle mass, the density the error is taken
#: against and the sound speed.
GuardScale = namedtuple("GuardScale", "fluid_code mass rho c_s")


@njit(cache=True)
def guard_scan(x, v, c, d, kind, scale, box, polymer, out, where):
    """One pass over this rank's rows for the step guards: ``out`` gets, per entry of `SCAN`, the worst
    value (1 for a non-finite row; -smallest leading minor of c, > 0 when c is not positive definite; the
    density error |m d - rho|/rho; the depth beyond a wall plane, box[0] and box[1] the fluid region's
    bounds, in length units; max|v|/c_s), ``where`` the row of each worst value (-1 if none)."""
    fluid_code, mass, rho_ref, c_s = scale.fluid_code, scale.mass, scale.rho, scale.c_s
    for k in range(out.shape[0]):
        out[k] = -np.inf
        where[k] = -1
    for i in range(x.shape[0]):
        bad = False
        for m in range(3):
            if not (math.isfinite(x[i, m]) and math.isfinite(v[i, m])):
                bad = True
        if polymer:
            for m in range(6):
                if not math.isfinite(c[i, m]):
                    bad = True
        if bad:
            if out[0] < 1.0:
                out[0] = 1.0
                where[0] = i
            continue
        if kind[i] != fluid_code:
            continue
        if polymer:
            # Sylvester: c is SPD iff its leading minors are > 0; the guard value is minus the smallest
            cxx, cxy, cxz, cyy, cyz, czz = c[i, 0], c[i, 1], c[i, 2], c[i, 3], c[i, 4], c[i, 5]
            m2 = cxx * cyy - cxy * cxy
            m3 = cxx * (cyy * czz - cyz * cyz) - cxy * (cxy * czz - cyz * cxz) + cxz * (cxy * cyz - cyy * cxz)
            worst = -min(cxx, min(m2, m3))
            if worst > out[1]:
                out[1] = worst
                where[1] = i
        err = abs(mass * d[i] - rho_ref) / rho_ref
        if err > out[2]:
            out[2] = err
            where[2] = i
        depth = 0.0
        for m in range(3):
            depth = max(depth, max(box[0, m] - x[i, m], x[i, m] - box[1, m]))
        if depth > out[3]:
            out[3] = depth
            where[3] = i
        ma = math.sqrt(v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2]) / c_s
        if ma > out[4]:
            out[4] = ma
            where[4] = i
