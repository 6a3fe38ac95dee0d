"""The fore-aft asymmetry measure of pair-shear-newtonian on synthetic trajectories whose symmetry is known
by construction (a passing and a swapping one, then each with a known defect)."""

import numpy as np
import pytest

from sphve.validation.shortrange_cases import fore_aft_asymmetry


def _passing(defect=0.0):
    t = np.linspace(-20, 20, 801)
    X = -0.5 * t  # from +10 through contact to -10
    Z = -0.5 - 0.4 * np.exp(-X**2 / 4) + defect * (t > 0) * (1 - np.exp(-t))  # Z(-X) = Z(X) if no defect
    return list(zip(t + 20, X, Z, strict=True))


def _swapping(defect=0.0):
    t = np.linspace(-15, 15, 601)
    X = 5.6 + 4.4 * (t / 15) ** 2  # turns back at X = 5.6
    Z = 0.5 * np.tanh(t / 3) * (1 + defect * (t > 0))  # Z(t) = -Z(-t) if no defect
    return list(zip(t + 15, X, Z, strict=True))


@pytest.mark.parametrize("make, kind", [(_passing, "passing"), (_swapping, "swapping")])
def test_symmetric_trajectories_measure_zero(make, kind):
    got, err, z_in, z_out = fore_aft_asymmetry(make(), 8.0)
    assert got == kind
    assert err < 1e-3, (z_in, z_out)  # interpolation error only


def test_defects_are_measured():
    _, err, _, _ = fore_aft_asymmetry(_passing(0.05), 8.0)
    assert err == pytest.approx(0.05, rel=0.02)  # the outgoing offset shifted by 0.05 (1 - e^-t ~ 1 there)
    _, err, z_in, _ = fore_aft_asymmetry(_swapping(0.2), 8.0)
    assert err == pytest.approx(0.2 * abs(z_in), rel=0.02)  # the outgoing |Z| 20% larger


def test_outgoing_branch_not_reached():
    path = _passing()[:450]  # stops just after contact
    assert fore_aft_asymmetry(path, 8.0)[1] is None
