"""Discrete viscous-operator moments: both forms tend to the continuum value 1 on fine lattices."""

from sphve.validation.lattice_moments import viscous_coefficients


def test_continuum_limit_and_lattice_deficit():
    # Reference: the continuum identity (physics.md 1, "continuum check"): coefficient exactly 1.
    ha_fine, mo_fine = viscous_coefficients(r_cut=4.0, dx=0.25)  # 16 particles per cut-off
    assert abs(ha_fine - 1.0) < 1e-3 and abs(mo_fine - 1.0) < 1e-3
    # At the paper's r_cut = 4 dx the Hu-Adams form is ~2.8% low (documented in README and cases.py).
    ha, mo = viscous_coefficients(r_cut=4.0, dx=1.0)
    assert 0.96 < ha < 0.98
    assert abs(mo - 1.0) < 1e-3
