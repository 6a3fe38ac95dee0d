"""`sphve study` (error against run time at a ladder of resolutions) and `sphve plan` (what a run costs)."""

import json
import math

import pytest

from sphve.cli import main
from sphve.core.simulation import Simulation
from sphve.run.resources import count_particles, plan
from sphve.scene import load_scene


def test_study_writes_rows_tables_and_plot(tmp_path, capsys):
    """Two coarse levels of couette-startup for both models: a row per level and model with the keys the
    issue names, the convergence order between levels, the CSV/Markdown tables and the plot."""
    assert main(["study", "couette-startup", "--res", "8,12", "--models", "sphve,paper", "--json",
                 "--out", str(tmp_path)]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines() if line.startswith("{")]
    assert len(rows) == 4
    for r in rows:
        assert {"case", "res", "n_particles", "steps", "wall_s", "error", "dt", "core_s"} <= set(r)
        assert r["error"] > 0 and r["n_particles"] > 0
    assert rows[1]["order"] is not None and math.isfinite(rows[1]["order"])
    assert rows[0]["overrides"] == ["model=sphve"] and rows[2]["overrides"] == ["model=paper"]
    assert rows[1]["n_particles"] > rows[0]["n_particles"]
    lines = (tmp_path / "study-couette-startup.csv").read_text().splitlines()
    assert len(lines) == 5 and lines[0].startswith("case,res,")
    table = (tmp_path / "study-couette-startup.md").read_text()
    assert "| couette-startup | model=paper | scene | L/dx = 12 |" in table
    assert (tmp_path / "study-couette-startup.png").stat().st_size > 10_000


def test_study_dt_factors_scale_every_limit(tmp_path, capsys):
    """`--dt-factors 1,1.5`: a series per factor, each row naming its factor, the four limit keys set to it
    and a starting dt 1.5 times the factor-1 one (to the rounding that makes t_end a whole number of steps:
    1/steps); the table names the factor and leaves the four keys out of the settings."""
    assert main(["study", "couette-startup", "--res", "8,12", "--dt-factors", "1,1.5", "--json",
                 "--out", str(tmp_path)]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines() if line.startswith("{")]
    assert [(r["dt_factor"], r["res"]) for r in rows] == [(1.0, 8), (1.0, 12), (1.5, 8), (1.5, 12)]
    assert {"time.viscous_factor=1.5", "time.acceleration_factor=1.5"} <= set(rows[2]["overrides"])
    for one, more in zip(rows[:2], rows[2:], strict=True):
        assert more["dt_start"] / one["dt_start"] == pytest.approx(1.5, rel=1.5 / more["steps"])
    table = (tmp_path / "study-couette-startup.md").read_text()
    assert "| couette-startup | model=sphve | 1.5 | L/dx = 12 |" in table


def test_study_bad_arguments_exit_2(capsys):
    for argv in (["study", "no-such-case"], ["study", "couette-startup", "--res", "10"],
                 ["study", "couette-startup", "--res", "a,b"], ["study", "couette-startup", "--models", "x"],
                 ["study", "couette-startup", "--dt-factors", "1,0"],
                 ["study", "couette-startup", "--dt-factors", "x"]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        assert len(capsys.readouterr().err.strip().splitlines()) == 1


@pytest.mark.parametrize("name", ["couette-startup", "sphere-in-shear", "periodic-box-oldroyd-b"])
def test_plan_counts_the_particles_a_run_builds(name):
    """The plan's particle count (lattice sites, less the fluid inside each sphere, plus its shells)
    against the particles a simulation builds: equal without spheres, within 1% with one."""
    scene = load_scene(name, ["domain.dx=0.5"] if name == "sphere-in-shear" else [])
    from mpi4py import MPI

    built = Simulation(scene, MPI.COMM_SELF).n_total()
    assert abs(count_particles(scene) - built) <= 0.01 * built


def test_plan_command(capsys):
    assert main(["plan", "couette-startup", "--ranks", "2"]) == 0
    out = capsys.readouterr().out
    assert "1,920 particles" in out and "set by the viscous limit x 1.25" in out and "core-hours" in out
    r = plan(load_scene("couette-startup"), ranks=2)
    # t_end 2 over 1.25 x the viscous limit 0.125 h^2 rho/eta_s = 2.315e-3 (h = 4 dx/3, dx = 0.05, rho 1,
    # eta_s = (1 - beta) eta = 0.3; the sound limit x 2 is 3.03e-3): 864 steps; Morris's constants (model
    # "paper") take 1,320, set by the sound limit 0.25 h/(c_s + wall speed)
    assert r["steps"] == 864 and r["dt_limit"] == "viscous" and r["dt_factor"] == 1.25
    assert r["predicted_wall_s"] > 0 and r["memory_bytes"] > 1920 * 100
    paper = plan(load_scene("couette-startup", ["model=paper"]), ranks=2)
    assert (paper["steps"], paper["dt_limit"], paper["dt_factor"]) == (1320, "sound", 1.0)


@pytest.mark.parametrize("p", [1.0, 2.0, 1.5])
def test_richardson_recovers_limit_and_order(p):
    """A quantity f = f0 + C (1/res)^p sampled at a/dx = 3, 4, 5 (unequal ratios): the extrapolate is f0
    and the fitted order p, to the bisection's precision."""
    from sphve.validation.study import richardson

    res = [3, 4, 5]
    f0, order, how = richardson(res, [0.8 + 0.3 * (1 / r) ** p for r in res])
    assert f0 == pytest.approx(0.8, abs=1e-9) and order == pytest.approx(p, abs=1e-6)
    assert how.startswith("order fitted")


def test_richardson_falls_back_to_first_order_without_monotone_levels():
    """Levels that go up then down fit no order: order 1 from the two finest, and it says so."""
    from sphve.validation.study import richardson

    f0, order, how = richardson([3, 4, 5], [0.90, 0.80, 0.85])
    assert order == 1.0 and "do not converge monotonically" in how
    assert f0 == pytest.approx(0.85 + 0.05 * (1 / 5) / (1 / 4 - 1 / 5))


def test_study_against_extrapolate_sets_errors_and_orders():
    """A case without an analytic reference: each level's error is against the extrapolate of all."""
    from sphve.validation.study import _against_extrapolate

    rows = [{"res": r, "value": 1.0 + 0.2 / r ** 2} for r in (3, 4, 5)]
    _against_extrapolate(rows)
    assert [r["error"] for r in rows] == pytest.approx([0.2 / r ** 2 for r in (3, 4, 5)], rel=1e-6)
    assert rows[0]["reference"]["richardson_extrapolate"] == pytest.approx(1.0)


@pytest.mark.parametrize("name, workload", [("couette-startup", "couette-cell"),
                                            ("poiseuille-newtonian", "newtonian-couette"),
                                            ("periodic-box-oldroyd-b", "oldroyd-b-box"),
                                            ("sphere-in-shear", "sphere-suspension")])
def test_plan_times_a_scene_by_its_fluid_model_and_solids(name, workload):
    """The bench workload that times a scene follows its solids and whether it has a polymer (a Newtonian
    scene runs about twice as fast per particle: no conformation work)."""
    from sphve.run.resources import workload_of

    scene = load_scene(name)
    assert workload_of(scene) == workload
    newtonian = load_scene(name, ["fluid.beta=0.0"])
    assert workload_of(newtonian) == {"couette-cell": "newtonian-couette", "oldroyd-b-box": "newtonian-box",
                                      "sphere-suspension": "newtonian-suspension"}.get(workload, workload)


def test_run_study_with_a_reference_from_its_levels(monkeypatch):
    """`run_study` of a case whose reference is the Richardson extrapolate: the errors and orders are set
    once every level ran, and each row carries its value, counts and the plan's predicted time."""
    from sphve.validation import study

    def runner(comm, res, overrides):
        return {"n_particles": 100 * res, "n_of_kinds": {"fluid": 90 * res, "wall": 10 * res, "sphere": 0},
                "polymer": True, "steps": 10 * res, "dt": 1.0 / res, "wall_s": 0.1 * res, "ranks": 1,
                "value": 0.8 + 0.4 / res ** 2, "error": None}

    fake = study.Study("a/dx", (3, 4, 5), runner, study._against_extrapolate)
    monkeypatch.setitem(study.STUDIES, "fake", fake)
    seen = []
    rows = study.run_study("fake", None, overrides=["model=sphve"], report=seen.append)
    assert seen == rows and [r["res"] for r in rows] == [3, 4, 5]
    assert [r["error"] for r in rows] == pytest.approx([0.5 / r ** 2 for r in (3, 4, 5)], rel=1e-6)
    assert rows[1]["order"] == pytest.approx(2.0, rel=1e-6) and "order" not in rows[0]
    assert all(r["predicted_wall_s"] > 0 for r in rows)


@pytest.mark.parametrize("workload", ["oldroyd-b-box", "newtonian-box", "couette-cell", "newtonian-couette",
                                      "sphere-suspension", "newtonian-suspension"])
def test_time_model_reproduces_the_bench_it_came_from(workload):
    """The per-kind costs of sphve/data/throughput.json, applied to the bench scenes they were measured on
    (n = 50, counted without building them), give back each workload's measured single-core throughput
    (2%: the counts are estimates, the sphere's fluid sites by its volume)."""
    from sphve.run.bench import _scene
    from sphve.run.resources import measured, particle_kinds, seconds_for

    scene = _scene(workload, 50)
    kinds = particle_kinds(scene)
    fixed = measured()["step_overhead_s"]["1"]
    per_step = seconds_for(kinds, 1, 1, 1, scene.fluid.polymer) - fixed
    rate = measured()["particle_steps_per_s_per_core"][workload]
    assert sum(kinds.values()) / per_step == pytest.approx(rate, rel=0.02)
