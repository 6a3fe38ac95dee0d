"""The shortened form of the commands (sphve/run/smoke.py) and the one launcher of self-launched jobs
(sphve/run/launch.py): what the docs-command test (test_docs_commands.py) rests on."""

import os
import subprocess
import sys

import pytest
from mpi4py import MPI

from sphve.cli import _without_launch_options
from sphve.core.simulation import Simulation
from sphve.run import launch, smoke
from sphve.scene import load_scene
from sphve.validation.cases import run_case


@pytest.fixture
def smoke_env(monkeypatch):
    monkeypatch.setenv(smoke.ENV_STEPS, "2")
    monkeypatch.delenv(smoke.ENV_PARTICLES, raising=False)


def test_no_cap_outside_a_smoke_run(monkeypatch):
    monkeypatch.delenv(smoke.ENV_STEPS, raising=False)
    assert smoke.steps() is None and smoke.max_particles() is None
    assert smoke.coarsening([16.0, 16.0, 64.0], 0.2, [1.0]) == 1.0


@pytest.mark.parametrize("text", ["0", "-3", "two", "1.5"])
def test_a_bad_cap_names_the_variable(monkeypatch, text):
    monkeypatch.setenv(smoke.ENV_STEPS, text)
    with pytest.raises(ValueError, match=f"SPHVE_SMOKE={text!r}"):
        smoke.steps()


def test_coarsening_keeps_the_lattice_whole_and_spheres_resolved(smoke_env):
    """sedimentation-paper (80 x 80 x 320 sites, a/dx = 5): x2 is the smallest factor that keeps every extent
    a multiple of dx and a/dx >= 2.5 (x2.5 would give 2.0); it cannot reach the 50,000-site budget, so
    the largest admissible factor is taken."""
    assert smoke.coarsening([16.0, 16.0, 64.0], 0.2, [1.0]) == 2.0
    # no sphere: the smallest factor within the budget (40^3 = 64,000 -> x1.25: 32^3 = 32,768)
    assert smoke.coarsening([2.0, 2.0, 2.0], 0.05, []) == 1.25
    # already small: unchanged
    assert smoke.coarsening([1.0, 1.0, 1.0], 0.05, []) == 1.0
    # a sphere already below 2.5 dx is never coarsened further
    assert smoke.coarsening([20.0, 20.0, 20.0], 0.1, [0.2]) == 1.0


def test_load_scene_coarsens_in_a_smoke_run(smoke_env):
    scene = load_scene("sedimentation-paper")
    assert scene.domain.dx == pytest.approx(0.4)
    assert scene.spheres[0].radius == 1.0


def test_a_simulation_stops_at_its_cap(smoke_env):
    """Two steps, then SmokeStop with the summary a result row reports; the runner's loop ends at the cap
    instead (cap_steps)."""
    sim = Simulation(load_scene("couette-startup"), MPI.COMM_SELF)
    sim.initialise()
    assert smoke.cap_steps(sim, 1000) == 2
    sim.step()
    sim.step()
    assert smoke.reached(sim)
    with pytest.raises(smoke.SmokeStop) as exc:
        sim.step()
    assert exc.value.summary["steps"] == 2 and exc.value.summary["n_particles"] == sim.n_total()
    assert sim.step_count == 2


def test_a_validation_case_in_a_smoke_run_reports_smoke(smoke_env):
    """No verdict: result "smoke", passed None, the error NaN (null in --json)."""
    res = run_case("couette-startup", MPI.COMM_SELF)
    assert res["result"] == "smoke" and res["passed"] is None
    assert res["error"] != res["error"] and res["steps"] == 2


def test_validate_prints_a_smoke_run_and_exits_0():
    env = dict(os.environ, SPHVE_SMOKE="2", NUMBA_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-m", "sphve.cli", "validate", "couette-startup"], env=env,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "couette-startup: smoke run" in out.stdout and "PASS" not in out.stdout


def test_launch_options_are_dropped_from_the_relaunched_command():
    argv = ["study", "x", "--ranks", "2", "--launcher=srun -n {ranks}", "--res", "10,20", "--ranks=3"]
    assert _without_launch_options(argv) == ["study", "x", "--res", "10,20"]


def test_child_environment_is_the_start_up_one(monkeypatch):
    """Python's os.environ (never the C environment an MPI singleton wrote into) plus Open MPI's root
    settings, without overriding what the user set."""
    monkeypatch.setenv("OMPI_ALLOW_RUN_AS_ROOT", "0")
    env = launch.child_env(threads=3)
    assert env["OMPI_ALLOW_RUN_AS_ROOT"] == "0" and env["OMPI_MCA_rmaps_base_oversubscribe"] == "1"
    assert env["NUMBA_NUM_THREADS"] == "3"
    assert not any(k.startswith("PMIX_") for k in env if k not in os.environ)


def test_a_failed_job_is_one_line_with_status_and_command():
    cmd, env = launch.python_job(1, ["-c", "import sys; sys.exit(7)"], template="env {ranks}=x")
    with pytest.raises(launch.LaunchError, match=r"status 7: env 1=x .*python"):
        launch.run(cmd, env, capture=True)


def test_bad_launcher_template_is_refused():
    with pytest.raises(ValueError, match="--launcher 'srun -n {nodes}'"):
        launch.check_template("srun -n {nodes}")
