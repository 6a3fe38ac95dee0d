"""`sphve study` (error against run time at a ladder of resolutions) and `sphve plan` (what a run costs)."""

import json
import math

import pytest

from sphve.cli import main
from sphve.resources import count_particles, plan
from sphve.scene import load_scene
from sphve.simulation import Simulation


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
    assert "| couette-startup | model=paper | L/dx = 12 |" in table
    assert (tmp_path / "study-couette-startup.png").stat().st_size > 10_000


def test_study_bad_arguments_exit_2(capsys):
    for argv in (["study", "no-such-case"], ["study", "couette-startup", "--res", "10"],
                 ["study", "couette-startup", "--res", "a,b"], ["study", "couette-startup", "--models", "x"]):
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
    assert "1,920 particles" in out and "set by the sound limit" in out and "core-hours" in out
    r = plan(load_scene("couette-startup"), ranks=2)
    assert r["steps"] == 1200 and r["predicted_wall_s"] > 0 and r["memory_bytes"] > 1920 * 100
