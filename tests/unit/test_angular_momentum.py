"""Angular momentum of the pair forces (issue 11), from the kernels' own outputs.

Reference: an isolated blob of fluid has no external torque, so sum_i m r_i x a_i = 0 exactly when every
pair force is central (the pressure and the paper's Hu-Adams viscous term). 1e-12 relative to
sum m |r||a| is round-off for ~900 particles (measured 2e-17). Morris's full-vector viscous term is not
central: the same check fails for it (measured 3e-4), which shows the test can fail.
"""

import numpy as np
import pytest
from mpi4py import MPI

from sphve.validation.angular import blob_simulation, polymer_residual, torque_residual


@pytest.mark.parametrize("model", ["sphve", "paper"])
def test_central_models_conserve_angular_momentum(model):
    sim = blob_simulation(MPI.COMM_SELF, model)
    sim.evaluate_rates()
    res, scale = torque_residual(sim)
    print(f"{model}: residual {res:.3e} of {scale:.3e}")
    assert scale > 0 and sim.n_owned > 500
    assert res <= 1e-12


def test_morris_form_fails_the_same_check():
    sim = blob_simulation(MPI.COMM_SELF, "morris")
    sim.evaluate_rates()
    res, _ = torque_residual(sim)
    print(f"morris: residual {res:.3e}")
    assert res > 1e-6


def test_sphere_pairs_conserve_it_around_a_sphere_in_shear():
    """Hu-Adams in the fluid-sphere pairs (model = "paper") is central, so the sphere's torque closes the
    balance to round-off. The default's Morris form at the surface is not central: it closes it only
    because the reaction's lever arm is the fluid partner's (spheres[].torque_arm = "fluid"); with the arm
    at the boundary particle (the paper's Eq. 7) the same pairs leave a residual (1.7e-3,
    docs/validation.md), the check that shows this one can fail."""
    res = {}
    for model, arm in (("paper", None), ("sphve", None), ("sphve", "boundary")):
        sim = blob_simulation(MPI.COMM_SELF, model, sphere=True, shear=1.0, torque_arm=arm)
        sim.evaluate_rates()
        res[(model, arm)] = torque_residual(sim)[0]
    print(f"sheared blob around a sphere: {res}")
    assert res[("paper", None)] <= 1e-12
    assert res[("sphve", None)] <= 1e-12
    assert res[("sphve", "boundary")] > 1e-4


def test_polymer_term_residual_is_reported():
    """The polymer pair force (tau_i/d_i^2 + tau_j/d_j^2) . e_ij is not along e_ij: it conserves angular
    momentum only to discretisation error (for a symmetric tau the lattice sum of r_ij (x) e_ij W' is
    nearly isotropic). Measured 1.4e-3 with a random conformation field on a jittered lattice; the bound
    here (2%) only guards against a gross error such as a transposed stress."""
    res, scale = polymer_residual(MPI.COMM_SELF)
    print(f"polymer term alone: residual {res:.3e} of {scale:.3e}")
    assert scale > 0 and res < 0.02


def test_torque_arm_moves_the_torque_only():
    """spheres[].torque_arm changes where the reactions act in the torque, never the forces (so drag and
    settling are the same under every arm); the three arms give three different torques here."""
    out = {}
    for arm in ("boundary", "fluid", "surface"):
        sim = blob_simulation(MPI.COMM_SELF, "sphve", sphere=True, shear=1.0, torque_arm=arm)
        sim.evaluate_rates()
        out[arm] = (sim.spheres.force[0].copy(), sim.spheres.torque[0].copy(), sim.p["a"].copy())
    f0, t0, a0 = out["boundary"]
    for arm in ("fluid", "surface"):
        f, t, a = out[arm]
        np.testing.assert_array_equal(f, f0)
        np.testing.assert_array_equal(a, a0)
        assert np.linalg.norm(t - t0) > 1e-3 * np.linalg.norm(t0)
    assert np.linalg.norm(out["fluid"][1] - out["surface"][1]) > 1e-3 * np.linalg.norm(t0)
