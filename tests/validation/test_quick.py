"""Quick forms of the `sphve validate` cases that run in the default suite (full forms are `slow`).

References: Waters & King start-up Couette series (physics.md 8.2) and homogeneous-shear start-up of
Oldroyd-B (8.3; under Lees-Edwards shear, the polymer stress of the virial against it; the Newtonian
shear stress against eta rate). Tolerances are the cases' own (2% of V; 1% relative on c), checked at the same
resolution as the full cases over the early sample times only (couette-startup includes the overshoot
at t ~ 0.28).
"""

import pytest
from mpi4py import MPI

from sphve.validation import shear_cases, shortrange_cases
from sphve.validation.cases import CASES, run_case

#: The quick forms' bounds, pinned here (a loosened tolerance in sphve/validation fails this test):
#: 1% of V for couette-startup and couette-steady, 1% relative for the Lees-Edwards stress.
QUICK = {"couette-startup": 0.01, "couette-steady": 0.01, "lees-edwards-newtonian": 0.01,
         "lees-edwards-oldroyd-b": 0.01}
#: the quick forms of `make validate-quick` only (about a minute each on one core); the default suite runs
#: their code paths at a size that takes seconds (below)
SLOW_QUICK = ("lees-edwards-newtonian", "lees-edwards-oldroyd-b")


@pytest.mark.parametrize("case", [pytest.param(c, marks=pytest.mark.slow) if c in SLOW_QUICK else c
                                  for c in QUICK])
def test_quick_case_passes(case):
    res = run_case(case, MPI.COMM_SELF, quick=True)
    print(res)
    assert res["error"] <= QUICK[case] and res["tolerance"] == QUICK[case], res
    assert res["passed"]
    assert res["steps"] > 100 and res["n_particles"] > 1000


@pytest.mark.parametrize("case", SLOW_QUICK)
def test_lees_edwards_quick_forms_at_l_over_dx_10(case, monkeypatch):
    """The Lees-Edwards quick forms through the whole case path (`sphve validate`'s row) in seconds: the
    same box at L/dx = 10 instead of 20, against the same exact references (Newtonian: sigma_xz = eta rate;
    Oldroyd-B: the start-up of homogeneous shear, physics.md 8.3) and the same 1% bound, which homogeneous
    shear keeps at this resolution too (measured 0.37% and 0.12%)."""
    monkeypatch.setitem(shear_cases.SIZE, "dx", 0.05)
    res = run_case(case, MPI.COMM_SELF, quick=True)
    assert res["tolerance"] == QUICK[case] and res["error"] <= QUICK[case] and res["passed"], res
    assert res["n_particles"] == 1000 and res["steps"] > 100


@pytest.mark.slow
@pytest.mark.full
@pytest.mark.parametrize("case", ["couette-startup", "couette-steady", "poiseuille-startup",
                                  "poiseuille-newtonian", "sphere-rotation-newtonian",
                                  "periodic-array-drag", "sphere-settling", "lees-edwards-newtonian",
                                  "lees-edwards-oldroyd-b"])
def test_full_case_passes(case):
    res = run_case(case, MPI.COMM_WORLD, quick=False)
    assert res["passed"], res


@pytest.mark.slow
@pytest.mark.parametrize("case", list(CASES))
def test_every_quick_form_runs_to_its_end(case):
    """`make validate-quick`: every case of `sphve validate`, the report-only ones included, runs its quick
    form to the end through `report.case_result` (no traceback) and reports a verdict of its own."""
    res = run_case(case, MPI.COMM_WORLD, quick=True)
    assert res["case"] == case and res["result"] in ("pass", "FAIL", "report", "smoke"), res
    assert res["steps"] > 0 and res["n_particles"] > 0


def test_quick_sphere_rotation_passes():
    """Free sphere at mid-gap of a Couette cell (a/dx = 4, 6a box): Omega_y / (gamma/2) within 3% of 1
    (Stokes: exactly 1, physics.md 8.6; 3% covers the confinement 2a/H = 1/3 and the shorter run) and a
    lateral force below 1% of 6 pi eta a (gamma a / 2)."""
    res = run_case("sphere-rotation-newtonian", MPI.COMM_SELF, quick=True)
    print(res)
    assert res["passed"], res
    assert abs(res["omega_ratio"] - 1) <= 0.03 and res["lateral_force"] <= 0.01


def test_quick_periodic_array_drag():
    """Fixed sphere in a periodic cube driven by a body force (phi = 0.125, a/dx = 5, 0.3 L^2/nu): at steady
    state the SPH force on the sphere (Eq. 7) balances the body force on all the fluid within 1% (momentum
    balance: exact), and K is within the a/dx ~ 5 tolerance of the full case, 4% of Zick & Homsy (1982)
    (physics.md 8.4; measured -3.0% here, -2.7% after the full case's longer run)."""
    res = run_case("periodic-array-drag", MPI.COMM_SELF, quick=True)
    print(res)
    run = res["runs"][0]
    assert abs(run["force_balance"] - 1) <= 0.01, run
    assert run["K_drift_last_20pct"] <= 0.005 and abs(run["K"] / run["K_ref"] - 1) <= 0.04, run


def test_quick_sphere_settling_conserves_momentum():
    """Free sphere pushed by F while the fluid carries -F: fluid + sphere momentum stays zero, to 1e-8 of
    the sphere's own momentum (equal and opposite pair forces, Eq. 7, and the rigid-body kick). The quick
    form (phi = 0.125, a/dx = 4.96) is judged by its own bound, the 4% of periodic-array-drag's a/dx ~ 5
    level at the same cell (in the sphere's frame the same flow), not the full form's 2% at phi = 0.064."""
    res = run_case("sphere-settling", MPI.COMM_SELF, quick=True)
    print(res)
    assert abs(res["momentum_x_over_sphere_momentum"]) <= 1e-8, res
    assert res["v_rel"] > 0 and res["v_drift_last_20pct"] <= 0.01
    assert res["tolerance"] == 0.04 and res["result"] == "pass" and res["passed"], res


@pytest.mark.parametrize("model", ["sphve", "morris"])
def test_quick_couette_steady_without_slip(model):
    """The uncapped artificial velocity (the default model and "morris"): steady Couette at L/dx = 20 has
    the imposed shear rate 2V/L in its core to 0.2%, the full case's bar (measured 2.0039 and 1.99946 of 2;
    the paper's cap slips by ~0.2 dx and gives 1.945 here, docs/validation.md), and the conformation meets
    the homogeneous-shear solution (physics.md 8.3)."""
    res = run_case("couette-steady", MPI.COMM_SELF, quick=True, overrides=[f"model={model}"])
    print(res)
    assert res["passed"], res
    assert abs(res["parameters"]["core_shear_rate"] / res["parameters"]["gamma_dot"] - 1) <= 2e-3, res


@pytest.mark.slow  # ~2 min on one core
def test_quick_squeeze_pair_calibrated():
    """Two spheres squeezed together by constant forces (a/dx = 4, 8a periodic box, from s = 1.5 a) with the
    default calibrated lubrication (lubrication.form = "calibrated", issue 28): the approach speed at gaps
    0.5, 0.2 and 0.1 a (from the gap's rate of change) within 5% of the exact two-sphere resistance
    (physics.md 8.5), the issue's gate; measured +1.5%, +0.5%, +0.4% (docs/validation.md). a/dx = 4 is one of
    the resolutions the table was fitted on; a/dx = 3 and 5 are the out-of-sample checks (scripts/
    squeeze_free.py)."""
    res = run_case("squeeze-pair", MPI.COMM_SELF, quick=True)
    print(res["gaps"])
    assert not res["missing_gaps"], res["gaps"]
    assert all(abs(r["error"]) <= 0.05 for r in res["gaps"]), res["gaps"]


@pytest.mark.slow  # ~3 min: the shortfall stays recorded (`pytest -m slow`), off the default suite
@pytest.mark.xfail(strict=True, reason="measured shortfall of the paper's law: with the shifted lubrication "
                   "at 1 dx SPH's resolved part is still counted twice at 0.1 a: -11.2% "
                   "(docs/validation.md); the calibrated form is what removes it")
def test_quick_squeeze_pair_shifted_at_one_dx():
    """The same with the paper's shifted law at 1 dx, the cut-off the cut-off study picks
    (docs/validation.md): within 10% at 0.5, 0.2, 0.1 a is the tolerance; measured +1.5%, +7.8%, -11.2%.
    Strict: an XPASS fails the suite."""
    res = run_case("squeeze-pair", MPI.COMM_SELF, quick=True,
                   overrides=["lubrication.form=shifted", "lubrication.cutoff=1.0"])
    print(res["gaps"])
    assert not res["missing_gaps"] and all(abs(r["error"]) <= 0.10 for r in res["gaps"]), res["gaps"]


@pytest.mark.slow  # ~4 min: the known shortfall stays recorded (`pytest -m slow`), off the default suite
@pytest.mark.xfail(strict=True, reason="measured shortfall of the paper's law: with the shifted lubrication "
                   "at 2 dx the SPH-resolved part of the squeeze is counted twice, -20% at s = 0.2 a")
def test_quick_squeeze_pair_shifted_at_two_dx():
    """The same with the shifted law at physics.md 4.2's recommended 2 dx (model = "paper"'s): measured
    +1.5%, -20.0%, -21.5% against the 10% tolerance. Strict: an XPASS fails the suite."""
    res = run_case("squeeze-pair", MPI.COMM_SELF, quick=True, overrides=["lubrication.form=shifted"])
    print(res["gaps"])
    assert not res["missing_gaps"] and all(abs(r["error"]) <= 0.10 for r in res["gaps"]), res["gaps"]


def test_quick_stiff_short_range():
    """Repulsion F_rep = 100, tau = 1000; 100x the squeeze force; a start at s = 2 s_min: no overlap (s > 0),
    finite, total momentum (fluid and spheres) conserved to 1e-10 relative (all forces are internal), and
    the time step stays the SPH one."""
    res = run_case("stiff-short-range", MPI.COMM_SELF, quick=True)
    print(res["runs"])
    assert res["passed"], res["runs"]
    assert all(r["min_gap"] > 0 and r["dt_limit"] == "viscous" for r in res["runs"])


@pytest.mark.slow  # ~1 min on one core: `make validate-quick`; its code path in seconds below
def test_quick_settle_floor():
    """A heavy sphere settles onto the floor of a z-channel (the closed box in the full case) with
    sphere-wall repulsion: at rest at the gap where Eq. 9 balances its net weight (within 10%; the reference
    is exact at hydrostatic rest), no fluid in the sphere or the walls. The fluid's residual speed is
    reported, not asserted (~1% of the settling speed, docs/validation.md)."""
    res = run_case("settle-floor", MPI.COMM_SELF, quick=True)
    print({k: res[k] for k in ("gap", "gap_ref", "min_gap", "fluid_inside", "fluid_speed_over_settling")})
    assert res["passed"] and res["fluid_inside"] == 0 and res["stopped_at"] is not None, res
    assert abs(res["gap"] / res["gap_ref"] - 1) <= 0.10


def test_settle_floor_path_at_a_over_dx_3(monkeypatch):
    """settle-floor's whole case path in seconds: a/dx = 3, a 3a cube, from s = 0.4 a. The sphere must come
    to rest (the case's at-rest stop) between the floor and its start, with no fluid particle inside it or
    the walls at any sampled step (the case's criterion, exact at any resolution). The 10% gap bound is the
    a/dx = 4 quick form's (`make validate-quick`): at a/dx = 3 the gap is measured 14% above the balance,
    which the row reports as a FAIL; only the path is checked here."""
    monkeypatch.setitem(shortrange_cases.SETTLE, "res_quick", 3)
    monkeypatch.setitem(shortrange_cases.SETTLE, "box_quick", (3.0, 3.0, 3.0))
    monkeypatch.setitem(shortrange_cases.SETTLE, "s0_quick", 0.4)
    res = run_case("settle-floor", MPI.COMM_SELF, quick=True)
    assert res["result"] in ("pass", "FAIL") and res["stopped_at"] is not None, res
    assert res["fluid_inside"] == 0 and 0 < res["min_gap"] <= res["gap"] < 0.4, res
