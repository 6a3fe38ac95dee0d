"""Quintic spline: normalisation and derivative (references: exact integrals, physics.md 1.1 and 2)."""

import numpy as np

from sphve.core.kernel import dw_quintic, kernel_constants, w_quintic


def test_kernel_integrates_to_one():
    # Reference: int W dV = 1 exactly with sigma_3 = 1/(120 pi); radial quadrature to 1e-10.
    h, hinv, wn, _ = kernel_constants(4.0)
    r = np.linspace(0, 3 * h, 200001)
    w = np.array([w_quintic(x, hinv, wn) for x in r])
    integral = np.trapezoid(4 * np.pi * r**2 * w, r)
    assert abs(integral - 1.0) < 1e-8


def test_lattice_sum_matches_physics_reference():
    # Reference: physics.md 1.1, sum_j W_ij dx^3 = 0.99988 on a perfect SC lattice with h = 4 dx / 3.
    dx = 1.0
    h, hinv, wn, _ = kernel_constants(4.0 * dx)
    k = np.arange(-5, 6)
    g = np.stack(np.meshgrid(k, k, k, indexing="ij"), -1).reshape(-1, 3) * dx
    r = np.linalg.norm(g, axis=1)
    s = sum(w_quintic(x, hinv, wn) for x in r) * dx**3
    assert abs(s - 0.99988) < 1e-5
    assert abs(w_quintic(0.0, hinv, wn) * dx**3 - 0.07386) < 1e-5


def test_derivative_matches_finite_difference():
    # Reference: central differences of W itself (second-order accurate, step 1e-6 h).
    h, hinv, wn, dwn = kernel_constants(0.8)
    eps = 1e-6 * h
    for q in [0.1, 0.5, 0.99, 1.01, 1.5, 2.2, 2.9]:
        r = q * h
        fd = (w_quintic(r + eps, hinv, wn) - w_quintic(r - eps, hinv, wn)) / (2 * eps)
        assert abs(dw_quintic(r, hinv, dwn) - fd) < 1e-6 * abs(fd) + 1e-9
    assert dw_quintic(3.0 * h, hinv, dwn) == 0.0 and w_quintic(3.0 * h, hinv, wn) == 0.0
