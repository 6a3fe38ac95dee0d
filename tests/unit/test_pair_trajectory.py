"""Batchelor & Green's relative trajectory of two spheres in simple shear (`validation.pair_trajectory`): the
references are exact properties of the equation, not its memory-grade coefficients."""

import numpy as np
import pytest

from sphve.validation.pair_trajectory import relative_velocity, trajectory, z_at


def test_without_interaction_the_pair_follows_the_shear():
    """A = B = 0: dX/dt = Z, Z constant (u = z e_x), so X falls linearly and Z stays put (exact)."""
    path = trajectory((10.0, 0.0, -0.8), 3.0, dt=0.01, mobility=lambda r: (0.0, 0.0))
    assert np.allclose(path[:, 2], -0.8, rtol=0, atol=1e-14)
    assert np.allclose(path[:, 1], 10.0 - 0.8 * path[:, 0], rtol=0, atol=1e-10)


def test_far_field_trajectory_is_fore_aft_symmetric():
    """Stokes flow is reversible: a pair that passes (offset 3 a, so r >= 3 a and the series holds) has
    Z(-X) = Z(X). At dt = 1e-3 the samples are ~3e-3 a apart in X and `z_at` reads a chord between them, so
    the two branches agree to the chord's error, ~1e-8 (1e-7 allowed; RK4's own is far smaller). The
    interaction pushes the pair outward (|Z| grows towards X = 0, the compressional quadrant)."""
    path = trajectory((10.0, 0.0, -3.0), -10.0, dt=1e-3)
    a = path[path[:, 1] > 0]
    b = path[path[:, 1] < 0]
    b = np.column_stack([b[:, 0], -b[:, 1], b[:, 2]])[::-1]  # the outgoing branch, |X| decreasing
    for x in (8.0, 5.0, 2.0, 1.0):
        assert z_at(a, x) == pytest.approx(z_at(b, x), abs=1e-7)
    assert z_at(a, 1.0) < z_at(a, 8.0) < -3.0


def test_relative_velocity_is_the_shear_minus_the_strain_part():
    """Along the line of centres at 45 degrees in the x-z plane (pure compression of the strain), the radial
    velocity is (1 - A) e.E.r and the tangential part of E.r is zero there."""
    r = 4.0
    rvec = r * np.array([1.0, 0.0, -1.0]) / np.sqrt(2.0)
    A = 5 / r ** 3 - 8 / r ** 5 + 25 / r ** 6
    v = relative_velocity(rvec)
    e = rvec / r
    assert v @ e == pytest.approx((1 - A) * (-0.5 * r), rel=1e-12)
