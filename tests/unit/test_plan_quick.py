"""`sphve plan` states the run's own time step; every validation result goes through one verdict.

Issue 34: the plan's dt left the wall speed out of the sound limit (couette-startup: 1.6667e-3 and 1200
steps planned, 1.5152e-3 and 1320 run); a composite case's stand-in for its simulation lacked what
`case_result` reads; a quick form was judged by its full form's bound.
"""

import time

import pytest
from mpi4py import MPI

from sphve.core.simulation import Simulation
from sphve.core.timestep import count_steps, scene_timestep, steps_to
from sphve.run.resources import plan
from sphve.scene import load_scene
from sphve.validation import cases, shear_cases, shortrange_cases, sphere_cases, suspension_cases
from sphve.validation.report import SMOKE, case_result, run_fields, verdict

# walls moving (the sound limit counts their speed), a body force, Lees-Edwards images, a free sphere,
# spheres under Lees-Edwards shear, a capped step count and a fixed dt
PLANNED = [("couette-startup", []), ("poiseuille-startup", []), ("bulk-shear-newtonian", []),
           ("rotation-small", []), ("suspension-rheology", []), ("couette-startup", ["time.max_steps=100"]),
           ("couette-startup", ["time.dt=1e-3"])]


@pytest.mark.parametrize("name,overrides", PLANNED)
def test_plan_states_the_time_step_and_steps_of_the_run(name, overrides):
    """The planned dt, its binding limit and the step count are those of a Simulation of the same scene
    after its first rate evaluation (where the run fixes its step count, `runner.run_scene`)."""
    scene = load_scene(name, overrides)
    r = plan(scene)
    sim = Simulation(scene, MPI.COMM_SELF)
    sim.initialise()
    run_steps = steps_to(sim, scene.time.t_end, scene.time.max_steps or None)
    assert (r["dt"], r["dt_limit"], r["steps"]) == (sim.dt, sim.timestep.binding, run_steps)
    assert r["limits"] == sim.timestep.limits


def test_couette_startup_plan_counts_the_wall_speed():
    """couette-startup at Morris's constants (model "paper"): walls at -+1 with c_s = 10, h = 4 dx / 3 =
    1/15: sound limit 0.25 h / (c_s + 1) = 1.515e-3, so 2 / dt rounds up to 1320 steps (the plan gave
    1.6667e-3 and 1200 without the walls); the default model's sound factor 2 doubles that limit."""
    ts = scene_timestep(load_scene("couette-startup", ["model=paper"]))
    assert ts.binding == "sound" and ts.limits["sound"] == pytest.approx(0.25 / 15 / 11)
    assert ts.steps == 1320 and ts.dt == pytest.approx(2.0 / 1320)
    assert scene_timestep(load_scene("couette-startup")).limits["sound"] == pytest.approx(2 * 0.25 / 15 / 11)


def test_count_steps_caps_and_continues():
    """The step count: a millionth of a step short of t_end is there; max_steps caps the total; a run
    part-way continues from its step and time."""
    assert count_steps(0.1, 1.0 - 1e-8) == 10
    assert count_steps(0.1, 1.05) == 11
    assert count_steps(0.1, 1.0, max_steps=4) == 4
    assert count_steps(0.1, 1.0, t=0.5, step=5) == 10


def _sim():
    return Simulation(load_scene("couette-startup"), MPI.COMM_SELF)


def test_case_result_of_a_finished_result_matches_that_of_its_simulation():
    """A composite case (poiseuille-newtonian-resolution) passes its finest level's result where a
    simulation goes: the result states the same run fields as one built from the simulation itself."""
    sim = _sim()
    level = case_result("poiseuille-newtonian", "q", 0.005, 0.01, sim, time.perf_counter(), {})
    out = case_result("poiseuille-newtonian-resolution", "q", 0.005, None, level, time.perf_counter(), {},
                      {"report_only": True})
    assert run_fields(out) == run_fields(level) == run_fields(sim)
    assert out["n_of_kinds"] == {"fluid": 1280, "wall": 640, "sphere": 0} and out["polymer"] is True
    assert (out["passed"], out["result"], out["tolerance"]) == (True, "report", None)


def test_verdicts():
    """pass / FAIL against a bound, report (passes), smoke (no verdict), and the other checks failing."""
    assert verdict(0.01, 0.02) == (True, "pass")
    assert verdict(0.03, 0.02) == (False, "FAIL")
    assert verdict(float("nan"), 0.02) == (False, "FAIL")
    assert verdict(0.5, None) == (True, "report")
    assert verdict(float("inf"), SMOKE) == (None, "smoke")
    assert verdict(0.01, 0.02, checks=False) == (False, "FAIL")
    assert verdict(0.01, SMOKE, checks=False) == (False, "FAIL")
    with pytest.raises(ValueError):
        verdict(0.01, "0.02")
    res = case_result("pair-shear-newtonian", "q", float("inf"), SMOKE, _sim(), time.perf_counter(), {})
    assert (res["passed"], res["result"], res["tolerance"]) == (None, "smoke", None)
    assert res["smoke_reason"] == "no bound for the quick form"


def test_quick_resolution_study_goes_through_case_result():
    """`sphve validate --json` stopped at this case (a stand-in without n_of_kinds): its quick form
    (L/dx = 10, 20) reports both levels with the finest level's run fields (~2 s)."""
    res = cases.run_case("poiseuille-newtonian-resolution", MPI.COMM_SELF, quick=True)
    assert res["result"] == "report" and res["passed"] is True and res["tolerance"] is None
    assert [lv["L/dx"] for lv in res["levels"]] == [10, 20]
    assert res["n_particles"] == res["levels"][-1]["n_particles"] == sum(res["n_of_kinds"].values())
    assert res["error"] == res["levels"][-1]["error"]


# Every case's quick-form bound: its own (the justification is beside each in sphve/validation), the
# full form's where the quick form is the same resolution and reference, or SMOKE where none applies.
QUICK_BOUNDS = {
    "couette-startup": (cases.STARTUP["couette-startup"]["tol_quick"], 0.01),
    "poiseuille-startup": (cases.STARTUP["poiseuille-startup"]["tol_quick"], 0.02),
    "couette-steady": (cases.STEADY["tol_quick"], 0.01),
    "poiseuille-newtonian": (cases.STARTUP["poiseuille-newtonian"]["tol_quick"], 0.01),
    "poiseuille-newtonian-resolution": (None, None),  # report only in both forms
    "sphere-rotation-newtonian": (sphere_cases.ROTATION["tol_quick"], 0.03),
    "periodic-array-drag": (sphere_cases.DRAG["tols"][0], 0.04),
    "sphere-settling": (sphere_cases.SETTLING["tol_quick"], 0.04),
    "squeeze-pair": (shortrange_cases.SQUEEZE["tol_quick"], 0.05),
    "squeeze-wall": (shortrange_cases.SQUEEZE["tol_quick"], 0.05),
    "slide-wall": (shortrange_cases.SLIDE["tol_quick"], 0.05),
    "roll-wall": (shortrange_cases.SLIDE["tol_quick"], 0.05),
    "settle-floor": (shortrange_cases.SETTLE["tol_quick"], 0.10),
    "stiff-short-range": (shortrange_cases.STIFF_TOL, 1e-10),
    "pair-shear-newtonian": (shortrange_cases.PAIR_SHEAR["tol_quick"], SMOKE),
    "pair-le-newtonian": (shortrange_cases.PAIR_LE["tol_quick"], SMOKE),
    "lees-edwards-newtonian": (shear_cases.TOL_QUICK, 0.01),
    "lees-edwards-oldroyd-b": (shear_cases.TOL_QUICK, 0.01),
    "dilute-suspension-viscosity": (suspension_cases.TOL_QUICK, SMOKE),
}


def test_every_quick_form_declares_its_bound():
    """A new case must state its quick form's bound here (and beside its parameters); no full-form
    tolerance moved."""
    assert set(QUICK_BOUNDS) == set(cases.CASES)
    for case, (declared, expected) in QUICK_BOUNDS.items():
        assert declared == expected, case
    full = {c: p["tol"] for c, p in cases.STARTUP.items()}
    assert full == {"couette-startup": 0.01, "poiseuille-startup": 0.02, "poiseuille-newtonian": 0.01}
    assert cases.STEADY["tol"] == 0.005 and cases.STEADY["shear_rate_tol"] == 0.002
    assert sphere_cases.SETTLING["tol"] == 0.02 and sphere_cases.ROTATION["tol"] == 0.01
    assert shortrange_cases.PAIR_SHEAR["tol"] == 0.02 and suspension_cases.TOL == 0.10
    assert shortrange_cases.PAIR_LE["tol"] == 0.02
    assert shortrange_cases.SLIDE["tol"] == 0.05
    assert shear_cases.TOL == 0.01 and sphere_cases.DRAG["tols"] == (0.04, 0.02, 0.02)
