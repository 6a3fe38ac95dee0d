"""The step guards: each fires on the state it is for, names the particle (id and position) or the spheres,
and a run it stops ends with exit status 3, a last frame and checkpoint-guard.h5 (checkpoint.h5 kept);
the automatic dt adapts to the acceleration limit and still reaches t_end; the stability matrix's quick
form classifies every cell (stable, or stopped with the reason)."""

import math
import os

import numpy as np
import pytest
from mpi4py import MPI

from sphve.cli import main
from sphve.core.simulation import Simulation
from sphve.core.state import FLUID
from sphve.physics.diagnostics import sym3_min_eigenvalue
from sphve.run.control import RunControl
from sphve.run.guards import GuardViolation, StepGuards, TimeStepControl
from sphve.scene import load_scene

CHANNEL = {"domain": {"size": [0.5, 0.5, 1.0], "dx": 0.1},
           "fluid": {"eta": 1.0, "beta": 0.5, "relaxation_time": 0.2, "c_s": 10.0},
           "walls": {"normal": "z", "velocity_high": [1.0, 0.0, 0.0]},
           "time": {"t_end": 1.0}}
TWO_SPHERES = {"domain": {"size": [3.0, 3.0, 3.0], "dx": 0.25}, "fluid": {"eta": 1.0, "c_s": 10.0},
               "spheres": [{"centre": [0.9, 1.5, 1.5], "radius": 0.5},
                           {"centre": [2.1, 1.5, 1.5], "radius": 0.5}],
               "time": {"t_end": 1.0}}


def _sim(data):
    sim = Simulation(load_scene(data), MPI.COMM_SELF)
    sim.initialise()
    sim.step()
    return sim


def _control(sim):
    """The run control of a run to the scene's t_end, started at the simulation's present state."""
    control = RunControl(sim.scene.time.t_end)
    control.start(sim)
    return control


def _fire(sim):
    with pytest.raises(GuardViolation) as exc:
        StepGuards(sim)(sim)
    return exc.value


def test_quiet_on_a_healthy_step():
    sim = _sim(CHANNEL)
    StepGuards(sim)(sim)  # no exception


def _a_fluid_row(sim):
    return int(np.flatnonzero(sim.p["kind"] == FLUID)[3])


def test_non_finite_names_the_particle():
    sim = _sim(CHANNEL)
    i = _a_fluid_row(sim)
    sim.p["v"][i, 1] = np.nan
    exc = _fire(sim)
    assert exc.guard == "non-finite" and f"particle {sim.p['gid'][i]} at (" in str(exc)
    assert "likely remedy: a smaller dt" in str(exc)


def test_conformation_not_positive_definite():
    """c with a negative eigenvalue (xx = -0.5): the guard reports that eigenvalue."""
    sim = _sim(CHANNEL)
    i = _a_fluid_row(sim)
    sim.p["c"][i] = [-0.5, 0.0, 0.0, 1.0, 0.0, 1.0]
    exc = _fire(sim)
    assert exc.guard == "conformation" and "smallest eigenvalue -0.5" in str(exc)


def test_min_eigenvalue_closed_form():
    """The closed form against numpy's eigvalsh on random symmetric matrices."""
    rng = np.random.default_rng(3)
    for _ in range(200):
        a = rng.normal(size=(3, 3))
        m = a + a.T
        ref = np.linalg.eigvalsh(m)[0]
        got = sym3_min_eigenvalue(m[0, 0], m[0, 1], m[0, 2], m[1, 1], m[1, 2], m[2, 2])
        assert abs(got - ref) <= 1e-12 * max(1.0, np.abs(m).max())


def test_density_error():
    sim = _sim(CHANNEL)
    i = _a_fluid_row(sim)
    sim.p["d"][i] *= 1.5
    exc = _fire(sim)
    assert exc.guard == "density" and "above guards.density_error = 0.3" in str(exc)


def test_mach():
    sim = _sim(CHANNEL)
    i = _a_fluid_row(sim)
    sim.p["v"][i] = [6.0, 0.0, 0.0]  # Mach 0.6 at c_s = 10
    exc = _fire(sim)
    assert exc.guard == "mach" and "Mach 0.6" in str(exc)


def test_particle_through_a_wall():
    sim = _sim(CHANNEL)
    i = _a_fluid_row(sim)
    sim.p["x"][i, 2] = -0.08  # 0.8 dx below the floor z = 0 (margin 0.5 dx)
    exc = _fire(sim)
    assert exc.guard == "wall" and "0.8 dx beyond a wall plane" in str(exc)


def test_sphere_overlap():
    sim = _sim(TWO_SPHERES)
    sim.spheres.centre[:, 0] = [0.9, 1.8]  # centres 0.9 apart, radii sum 1.0
    exc = _fire(sim)
    assert exc.guard == "overlap" and "spheres 0 and 1 overlap by 0.1" in str(exc)


def test_sphere_overlap_across_the_sheared_boundary():
    """Under Lees-Edwards shear the image of a sphere one box up z is displaced by the offset along x: two
    spheres that touch only through that image overlap (the guard must wrap with the offset)."""
    sim = _sim(dict(TWO_SPHERES, shear={"rate": 1.0}))
    s = sim.spheres
    s.set_time(1.0 / 3.0)
    off = s.offset
    assert 0.5 < off % 3.0 < 2.5  # large enough that the plain periodic wrap sees no contact
    s.centre[0] = [2.0, 1.5, 2.7]
    s.centre[1] = [(2.0 - off) % 3.0, 1.5, 0.2]  # the image of 1 one box up: right above 0, 0.5 apart
    exc = _fire(sim)
    assert exc.guard == "overlap" and "spheres 0 and 1 overlap by 0.5" in str(exc)


def test_automatic_dt_adapts_and_still_reaches_t_end():
    """max|a| above what dt allows: the automatic dt shrinks to an integer division of the time left."""
    sim = _sim(CHANNEL)
    run = _control(sim)
    control = TimeStepControl(sim, run)
    old = sim.dt
    sim.max_accel = 16 * sim.coef.h / (0.25 * old) ** 2  # an acceleration limit of old / 4
    control(sim)
    assert control.changes == 1 and sim.dt <= old / 4
    assert math.isclose(sim.t + (run.end_step - sim.step_count) * sim.dt, 1.0, rel_tol=1e-12)


def test_fixed_dt_above_the_acceleration_limit_stops():
    data = dict(CHANNEL, time={"t_end": 1.0, "dt": 1e-3})
    sim = _sim(data)
    sim.max_accel = 1e12
    with pytest.raises(GuardViolation) as exc:
        TimeStepControl(sim, _control(sim))(sim)
    assert exc.value.guard == "acceleration" and "below the fixed time.dt = 1.0000e-03" in str(exc.value)


def test_a_run_stopped_by_a_guard(tmp_path, capsys):
    """The forced dt 10 x the limit of the issue: one line naming the guard, exit 3, the last frame and
    checkpoint-guard.h5 written, no checkpoint.h5 made from the broken state."""
    with pytest.raises(SystemExit) as exc:
        main(["run", "couette-startup", "--out", str(tmp_path), "--set", "time.dt=0.01515",
              "--set", "time.force_dt=true"])
    assert exc.value.code == 3
    err = capsys.readouterr().err.strip().splitlines()
    line = [e for e in err if e.startswith("sphve: stopped:")]
    assert len(line) == 1 and "guard 'mach'" in line[0] and "likely remedy" in line[0]
    assert "checkpoint-guard.h5" in line[0]
    assert os.path.exists(tmp_path / "checkpoint-guard.h5") and not os.path.exists(tmp_path / "checkpoint.h5")
    from sphve.io.checkpoint import read_header
    from sphve.io.h5md import read_frame

    head = read_header(str(tmp_path / "checkpoint-guard.h5"))
    assert head["reason"] == "guard mach" and read_frame(tmp_path / "sphve.h5", -1)["step"] == head["step"]


def test_quick_stability_matrix():
    """Every cell of the quick matrix ends stable or stopped with a named guard and a remedy; the two
    set-ups the issue saw diverge silently (a forced dt 10 x the limit, a Poiseuille body force x10^4)
    are stopped by a guard within their steps."""
    from sphve.validation.stability import run_matrix

    rows = run_matrix(MPI.COMM_SELF, quick=True)
    for r in rows:
        assert r["outcome"] in ("stable", "stopped"), r
        if r["outcome"] == "stopped":
            assert r["reason"].startswith("guard '") and "likely remedy" in r["reason"], r
        else:
            assert r["steps"] == r["steps_asked"] and math.isfinite(r["kinetic_energy"]), r
    by = {r["cell"]: r for r in rows}
    assert by["fixed dt 10 x the limit (forced)"]["outcome"] == "stopped"
    assert by["Poiseuille body force x10^4"]["outcome"] == "stopped"
