"""Command line: one-line errors with exit status 2, built-in list, info, and a short run's H5MD file."""

import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

from sphve.cli import main
from sphve.core.state import WALL
from sphve.io.h5md import read_frame
from sphve.scene import load_scene


def _sphve(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "sphve.cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=600)


def test_unknown_key_exits_2_with_suggestion():
    out = _sphve("run", "couette-startup", "--set", "fluid.bta=0.5")
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1
    assert "fluid.bta" in lines[0] and "did you mean 'fluid.beta'" in lines[0]


@pytest.mark.parametrize("override,fragment", [
    ("fluid.beta=1.0", "fluid.beta = 1.0 is out of range"),
    ("fluid.eta=-1", "fluid.eta = -1"),
    ("domain.r_cut=1.5", "domain.r_cut = 1.5"),
    ("time.dt=1.0", "time.dt = 1 exceeds the stability limit"),
])
def test_bad_values_exit_2(override, fragment):
    with pytest.raises(SystemExit) as exc:
        main(["run", "couette-startup", "--set", override, "--out", "/nonexistent-never-written"])
    assert exc.value.code == 2


def test_missing_scene_file_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", "no-such-scene"])
    assert exc.value.code == 2
    assert "no-such-scene" in capsys.readouterr().err


def test_scenes_and_info(capsys):
    assert main(["scenes"]) == 0
    listed = capsys.readouterr().out
    for name in ("couette-startup", "poiseuille-startup", "couette-steady", "poiseuille-newtonian"):
        assert name in listed
    assert main(["info"]) == 0
    info = capsys.readouterr().out
    assert "h5py MPI" in info and "numba threads" in info and "size 1" in info


def test_run_writes_h5md(tmp_path, capsys):
    assert main(["run", "couette-startup", "--out", str(tmp_path), "--max-steps", "6",
                 "--set", "output.every=0.003", "--set", "output.log_every=3"]) == 0
    log = capsys.readouterr().out
    assert "set by the" in log and "step       6/6" in log
    first = log.splitlines()[0]
    model = ("model 'sphve': viscous hu-adams (fluid pairs), morris (boundary pairs); "
             "walls cap inf floor 0.5 dx")
    assert model in first, first
    path = tmp_path / "sphve.h5"
    with h5py.File(path, "r") as f:
        assert tuple(f["h5md"].attrs["version"]) == (1, 1)
        pos = f["particles/all/position"]
        n_frames, n = pos["value"].shape[:2]
        assert n_frames >= 3 and pos["step"].shape == (n_frames,) and pos["time"].shape == (n_frames,)
        ids = f["particles/all/id/value"][-1]
        assert len(np.unique(ids)) == n
        assert f["particles/all/conformation/value"].shape == (n_frames, n, 6)
        par = f["parameters"].attrs
        # the resolved model keys, and the scene as strict JSON (inf written as "inf") that loads back
        assert par["model"] == "sphve" and par["fluid.boundary_viscous_form"] == "morris"
        assert np.isinf(par["walls.ratio_cap"]) and par["walls.d_floor"] == 0.5
        scene = json.loads(par["scene_json"], parse_constant=lambda c: pytest.fail(f"non-JSON {c}"))
        assert scene["walls"]["ratio_cap"] == "inf"
        same = load_scene("couette-startup", ["output.every=0.003", "output.log_every=3"])
        assert load_scene(scene) == same
    fr = read_frame(path, -1)
    assert fr["step"] == 6
    walls = fr["species"] == WALL
    assert np.allclose(np.abs(fr["velocity"][walls, 0]), 1.0)


@pytest.mark.parametrize("layouts", ["1x", "2x0", "abc"])
def test_bench_bad_layouts_exit_2(layouts, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "--layouts", layouts, "--no-start-up"])
    assert exc.value.code == 2
    assert layouts in capsys.readouterr().err


def test_bench_default_layouts_per_workload():
    """Without --layouts the Oldroyd-B box runs 1x1, 2x1, 1x2 and every other workload 1x1 (issue 5)."""
    from sphve.run.bench import DEFAULT_LAYOUTS, WORKLOADS

    assert DEFAULT_LAYOUTS["oldroyd-b-box"] == [(1, 1), (2, 1), (1, 2)]
    assert set(DEFAULT_LAYOUTS) <= set(WORKLOADS)


def test_bench_suspension_too_small_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "--n", "20", "--workloads", "sphere-suspension", "--no-start-up"])
    assert exc.value.code == 2
    assert "sphere-suspension needs n > 20" in capsys.readouterr().err


@pytest.mark.parametrize("argv, needle", [(["--ranks", "1,x"], "--ranks '1,x'"),
                                          (["--ranks", "0"], "--ranks '0'"),
                                          (["--ranks", "1", "--layouts", "1x1"], "not both"),
                                          (["--repeat", "0"], "--repeat 0")])
def test_bench_bad_ranks_or_repeat_exit_2(argv, needle, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", *argv, "--no-start-up"])
    assert exc.value.code == 2
    assert needle in capsys.readouterr().err


def test_bench_repeat_reports_the_median_run(monkeypatch):
    """--repeat runs every layout in turn and keeps the median run's figures (noisy machines)."""
    import sphve.run.bench as bench

    times = iter([0.3, 0.1, 0.2])

    def fake(workload, ranks, threads, n, steps, launcher=None):
        t = next(times)
        return {"workload": workload, "ranks": ranks, "threads": threads, "s_per_step": t,
                "s_per_step_median": t, "particle_steps_per_s": 1.0 / t}

    monkeypatch.setattr(bench, "_run_worker", fake)
    res = bench.launch([(1, 1)], ["newtonian-box"], 10, 1, True, repeat=3)
    assert res[0]["s_per_step"] == 0.2
    assert res[0]["runs_particle_steps_per_s"] == pytest.approx([1 / 0.3, 1 / 0.1, 1 / 0.2])


def test_morris_form_with_free_spheres_warns():
    from sphve.run.runner import model_warning

    assert model_warning(load_scene("sphere-in-shear")) is None
    note = model_warning(load_scene("sphere-in-shear", ["model=morris"]))
    assert note.startswith("warning: fluid.viscous_form = 'morris' with free spheres [0]")
    fixed = load_scene("sphere-in-shear", ["model=morris", "spheres.0.motion=fixed"])
    assert model_warning(fixed) is None
    assert model_warning(load_scene("couette-startup", ["model=morris"])) is None


def test_warm_runs_one_step_per_scene_and_reports_the_cache(capsys):
    """`sphve warm couette-steady` steps the scene once and says whether the kernel cache changed (it
    cannot have on the second call: the first compiled or loaded everything); an unknown scene exits 2
    naming it; a paper scene above --limit is skipped, not built."""
    assert main(["warm", "couette-steady"]) == 0
    assert main(["warm", "couette-steady"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-2].startswith("warm couette-steady:") and "nothing new to compile" in out[-2]
    assert out[-1].startswith("warmed 1 scene(s) in ")
    assert main(["warm", "sedimentation-paper"]) == 0
    assert "skipped (2,672,800 particles > 120,000" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exc:
        main(["warm", "no-such-scene"])
    assert exc.value.code == 2


def test_validate_and_stability_tables_from_json_lines(tmp_path, capsys):
    """`--table FILE` prints one Markdown row per JSON line (log lines skipped) and runs nothing: a pass, a
    FAIL and a guard-stopped row of validate, one cell of stability; a missing file exits 2 naming it."""
    rows = [{"case": "a", "quantity": "q", "error": 0.012, "tolerance": 0.02, "passed": True,
             "n_particles": 10, "ranks": 2, "steps": 5, "wall_s": 1.2, "parameters": {"Re": 0.05}},
            {"case": "b", "quantity": "x|y", "error": 0.5, "tolerance": 0.02, "passed": False,
             "n_particles": 10, "ranks": 2, "steps": 5, "wall_s": 1.0, "parameters": {}},
            {"case": "c", "quantity": "stopped", "error": float("inf"), "tolerance": None, "passed": False,
             "result": "FAIL", "guard": "overlap", "n_particles": 10, "ranks": 1, "steps": 3, "wall_s": 0.5,
             "parameters": {}}]
    path = tmp_path / "v.jsonl"
    path.write_text("a log line\n" + "".join(json.dumps(r) + "\n" for r in rows))
    assert main(["validate", "--table", str(path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 5 and out[0].startswith("| case |")
    assert "| a | q | 1.20% | 2% | pass | 10 | 2 | 5 | 1 | Re=0.05 |" == out[2]
    assert "| b | x\\|y | 50.00% | 2% | FAIL |" in out[3] and "FAIL (guard overlap)" in out[4]
    cell = {"group": "g", "cell": "c", "outcome": "stable", "steps": 7, "t": 0.5, "dt0": 1e-3, "dt": 5e-4,
            "binding": "viscous", "max_density_error": 0.01, "min_eig_c": None, "reason": ""}
    path.write_text(json.dumps(cell) + "\n")
    assert main(["stability", "--table", str(path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 3
    assert "| g | c | **stable** | 7 | 0.5 | 1.000e-03 -> 5.000e-04 | viscous | 0.01 |" in out[2]
    with pytest.raises(SystemExit) as exc:
        main(["validate", "--table", str(tmp_path / "none.jsonl")])
    assert exc.value.code == 2 and "none.jsonl" in capsys.readouterr().err
