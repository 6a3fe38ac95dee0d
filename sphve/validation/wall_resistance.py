"""Exact resistance of a sphere moving parallel to a plane wall in Stokes flow: O'Neill's (1964) bispherical
series for translation and Dean & O'Neill's (1963) for rotation, as collected by Goldman, Cox & Brenner (1967)
(GCB), evaluated here to ~1e-12 (docs/references.md).

Convention (GCB): x along U, z from the wall into the fluid, rotation about y; translation F_x = 6 pi eta a U
F*_t, T_y = 8 pi eta a^2 U T*_t; rotation F_x = 6 pi eta a^2 Omega F*_r, T_y = 8 pi eta a^3 Omega T*_r
(F*_t < 0, T*_t > 0, F*_r > 0, T*_r < 0). Both problems share one tridiagonal system for the coefficients
A_n (k_n = (n + 1/2) coth((n + 1/2) alpha) - coth alpha, cosh alpha = h/a); only its right-hand side
differs, and force and torque are single sums. Reciprocity F*_r = (4/3) T*_t holds to 1e-15 (an independent
check: one comes from each solution); tests/unit/test_analytic.py checks GCB's tabulated values.
"""

import numpy as np
from scipy.linalg import solve_banded

_SQ2 = np.sqrt(2.0)


def _k(m, al):
    return (m + 0.5) / np.tanh((m + 0.5) * al) - 1.0 / np.tanh(al)


def _exp_over_sinh(x):
    """e^-x / sinh x without overflow."""
    return -2.0 * np.exp(-2.0 * x) / np.expm1(-2.0 * x)


def _inv_sinh(x):
    """1 / sinh x without overflow (x > 0)."""
    return -2.0 * np.exp(-x) / np.expm1(-2.0 * x)


def _coefficients(al, n_terms, rhs):
    """A_0..A_{N+1} (A_0 = A_{N+1} = 0) of the shared tridiagonal system."""
    n = np.arange(1, n_terms + 1, dtype=float)
    an = (2 * n - 1) * _k(n - 1, al) - (2 * n - 3) * _k(n, al)
    bn = (2 * n + 5) * _k(n, al) - (2 * n + 3) * _k(n + 1, al)
    band = np.zeros((3, n_terms))
    band[0, 1:] = (bn * (n + 2) / (2 * n + 3))[:-1]
    band[1, :] = -(n * an + (n + 1) * bn) / (2 * n + 1)
    band[2, :-1] = (an * (n - 1) / (2 * n - 1))[1:]
    out = np.zeros(n_terms + 2)
    out[1:n_terms + 1] = solve_banded((1, 1), band, rhs)
    return out


def _sums(al, A, n_terms, extra_e, extra_c):
    """The force sum sum(E_n + n(n+1) C_n) and the torque sum of the solution A."""
    n = np.arange(0, n_terms + 1, dtype=float)
    am1 = np.concatenate(([0.0], A[0:n_terms]))
    a0, ap1 = A[0:n_terms + 1], A[1:n_terms + 2]
    kn = _k(n, al)
    e = kn * ((n - 1) * n / (2 * n - 1) * am1 - (n + 1) * (n + 2) / (2 * n + 3) * ap1) + extra_e
    c = -2.0 * kn * ((n - 1) / (2 * n - 1) * am1 - a0 + (n + 2) / (2 * n + 3) * ap1) + extra_c
    c[0] = 0.0
    b = (n - 1) * am1 - (2 * n + 1) * a0 + (n + 2) * ap1
    b[0] = 0.0
    d = 0.5 * ((n + 1) * (n + 2) * ap1 - (n - 1) * n * am1)
    cth = 1.0 / np.tanh(al)
    ex = np.exp(-(2 * n + 1) * al)
    nn = n * (n + 1)
    force = np.sum(e + nn * c)
    torque = np.sum((2 + ex) * (nn * (2 * a0 + c * cth) - (2 * n + 1 - cth) * e)
                    + (2 - ex) * (nn * b * cth - (2 * n + 1 - cth) * d))
    return force, torque


def _terms(al):
    return int(max(60, 60.0 / al))


def translation(h):
    """(F*_t, T*_t) of a sphere translating parallel to the wall without rotating, centre at h/a."""
    if not h > 1.0:
        raise ValueError(f"h/a = {h!r}: the sphere must be clear of the wall (h/a > 1)")
    al = float(np.arccosh(h))
    n_terms = _terms(al)
    x = (np.arange(1, n_terms + 1) + 0.5) * al
    rhs = _SQ2 * (2.0 / np.tanh(x) - 1.0 / np.tanh(x - al) - 1.0 / np.tanh(x + al))
    A = _coefficients(al, n_terms, rhs)
    m = np.arange(0, n_terms + 1, dtype=float)
    force, torque = _sums(al, A, n_terms, 2 * _SQ2 * _exp_over_sinh((m + 0.5) * al), 0.0)
    sh = np.sinh(al)
    return float(-(_SQ2 / 6.0) * sh * force), float(torque * sh**2 / (12.0 * _SQ2))


def rotation(h):
    """(F*_r, T*_r) of a sphere rotating about an axis parallel to the wall, its centre fixed at h/a."""
    if not h > 1.0:
        raise ValueError(f"h/a = {h!r}: the sphere must be clear of the wall (h/a > 1)")
    al = float(np.arccosh(h))
    n_terms = _terms(al)
    sh = np.sinh(al)
    n = np.arange(1, n_terms + 1, dtype=float)
    x = (n + 0.5) * al
    bracket = ((2 * n + 1) ** 2 * (np.exp(al) / (2 * n - 1) + np.exp(-al) / (2 * n + 3)) * _exp_over_sinh(x)
               - np.exp(-x) * ((2 * n - 1) * _inv_sinh(x - al) + (2 * n + 3) * _inv_sinh(x + al)))
    A = _coefficients(al, n_terms, -_SQ2 / ((2 * n + 1) * sh) * bracket)
    m = np.arange(0, n_terms + 1, dtype=float)
    xm = (m + 0.5) * al
    lam = -(np.exp(-(m - 0.5) * al) / (2 * m - 1) - np.exp(-(m + 1.5) * al) / (2 * m + 3)) / _SQ2
    extra_e = _SQ2 * (2 * m + 1) * _exp_over_sinh(xm) - lam / sh * _inv_sinh(xm)
    force, torque = _sums(al, A, n_terms, extra_e, 4.0 * lam / sh * _inv_sinh(xm))
    return float(-(_SQ2 / 6.0) * sh**2 * force), float(-(1.0 - torque * sh**3 / (4.0 * _SQ2)) / 3.0)


def wall_resistance(gap, a=1.0):
    """(F*_t, T*_t, F*_r, T*_r) at surface gap ``gap`` (GCB's convention and signs, module docstring)."""
    h = 1.0 + gap / a
    return translation(h) + rotation(h)
