"""User-facing defects of the command line and the job scripts (issue 34): a closed stdout, bracket indices in
--set, strict JSON rows, the slice plane, `sphve post --benchmark` on a runs glob, and the scripts' --help."""

import glob
import io
import json
import math
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from sphve.cli import main
from sphve.run import logs
from sphve.scene import SceneError, apply_overrides, builtin_scenes, load_scene, scene_data

ROOT = Path(__file__).resolve().parents[2]
SPHVE = ROOT / ".venv" / "bin" / "sphve"


def _no_constant(name):
    """parse_constant of a strict JSON reader: NaN, Infinity and -Infinity are refused."""
    raise ValueError(f"not strict JSON: {name}")


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    """A 2-step coarse rotation-small run (dx = 0.5, sphere radius 1.2: a/dx = 2.4) with a per-body row every
    step; its folder."""
    out = tmp_path_factory.mktemp("runs") / "r1.2"
    assert main(["run", "rotation-small", "--out", str(out), "--max-steps", "2", "--set", "domain.dx=0.5",
                 "--set", "spheres.0.radius=1.2", "--set", "output.bodies_every=1"]) == 0
    return out


class _ClosedPipe(io.TextIOBase):
    """A stdout whose reader has gone: every write raises BrokenPipeError; no file descriptor."""

    def write(self, text):
        raise BrokenPipeError(32, "Broken pipe")

    def fileno(self):
        raise io.UnsupportedOperation("fileno")


# 1. a closed stdout

def test_closed_stdout_ends_the_command_quietly():
    """`sphve scenes | head -1` gets its one line and nothing on stderr (it printed 17 'Logging error'
    tracebacks); a reader gone before the first line (`| true`) ends sphve with 141, no traceback."""
    out = subprocess.run(f"{SPHVE} scenes | head -1", shell=True, cwd=ROOT, capture_output=True, text=True,
                         timeout=120)
    assert len(out.stdout.splitlines()) == 1 and out.stdout.split()[0] == min(builtin_scenes())
    for word in ("Traceback", "BrokenPipe", "Logging error"):
        assert word not in out.stderr, out.stderr
    gone = subprocess.run(f"set -o pipefail; {SPHVE} scenes | true", shell=True, executable="/bin/bash",
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert gone.returncode == 141 and gone.stderr == "", gone.stderr


def test_log_handler_hands_a_broken_pipe_to_the_command(monkeypatch, capsys):
    """The log handler raises BrokenPipeError instead of printing '--- Logging error ---' and going on, and
    main() turns it into exit 141 without a traceback."""
    from mpi4py import MPI

    log = logs.configure(MPI.COMM_WORLD)
    monkeypatch.setattr("sys.stdout", _ClosedPipe())
    with pytest.raises(BrokenPipeError):
        log.info("a line nobody reads")
    assert main(["scenes"]) == 141
    monkeypatch.undo()
    err = capsys.readouterr().err
    assert "Logging error" not in err and "Traceback" not in err


# 2. --set NAME[i].key

def test_bracket_indices_in_overrides_are_the_dotted_ones():
    """`spheres[0].radius=1.2` sets the first sphere's radius (it was refused: "did you mean 'spheres'"), and
    `walls[1].normal` (a deeper [[walls]] list) is `walls.1.normal`."""
    assert load_scene("rotation-small", ["spheres[0].radius=1.2"]).spheres[0].radius == 1.2
    brackets, dots = scene_data("sedimentation-small"), scene_data("sedimentation-small")
    apply_overrides(brackets, ['walls[1].normal="x"', "spheres[2].centre=[1.0, 2.0, 3.0]"])
    apply_overrides(dots, ['walls.1.normal="x"', "spheres.2.centre=[1.0, 2.0, 3.0]"])
    assert brackets == dots and brackets["walls"][1]["normal"] == "x"
    assert brackets["spheres"][2]["centre"] == [1.0, 2.0, 3.0]


@pytest.mark.parametrize("item", ["spheres[x].radius=1.2", "spheres[0.radius=1.2", "spheres0].radius=1.2",
                                  "spheres[].radius=1.2", "[0].radius=1.2", "spheres[0]radius=1.2"])
def test_malformed_bracket_overrides_are_one_line_errors(item):
    """A malformed bracket is a one-line SceneError naming the whole override (not a KeyError, not a
    silently created key)."""
    with pytest.raises(SceneError, match=re.escape(repr(item))) as exc:
        load_scene("rotation-small", [item])
    assert "\n" not in str(exc.value) and "NAME[INDEX]" in str(exc.value)


# 3. strict JSON rows

def test_json_line_writes_non_finite_floats_as_null():
    """NaN and +-inf (Python's and numpy's, nested in dicts, lists, arrays) come out as null and the line
    reads back with a strict reader; numpy integers are numbers; a scene dict's "inf" string stays."""
    from sphve.scene.load import json_safe

    row = {"nan": float("nan"), "inf": [np.float32("inf"), {"neg": np.float64(-np.inf)}],
           "arr": np.array([1.5, np.nan]), "n": np.int64(3), "ok": 0.25,
           "scene": json_safe({"walls": {"ratio_cap": math.inf}})}
    back = json.loads(logs.json_line(row), parse_constant=_no_constant)
    assert back == {"nan": None, "inf": [None, {"neg": None}], "arr": [1.5, None], "n": 3, "ok": 0.25,
                    "scene": {"walls": {"ratio_cap": "inf"}}}
    assert json.loads(logs.json_line(float("nan")), parse_constant=_no_constant) is None


def test_post_benchmark_json_rows_are_strict_json(run_folder, tmp_path, capsys):
    """A 2-step rotation run spans less than two averaging windows, so its 'earlier' mean is NaN: the --json
    row says null there (it said NaN, which strict readers refuse)."""
    capsys.readouterr()
    assert main(["post", "--benchmark", "rotation", str(run_folder), "--png", str(tmp_path / "r.png"),
                 "--json"]) == 0
    rows = [json.loads(x, parse_constant=_no_constant) for x in capsys.readouterr().out.splitlines()
            if x.startswith("{")]
    assert len(rows) == 1 and rows[0]["earlier"] is None and math.isfinite(rows[0]["omega_ratio"])


# 4. the slice plane

def test_lattice_plane_is_the_nearest_plane_of_jittered_particles():
    """Planes at 0.1 + 0.2 k with +-0.02 jitter: y = 4.04 and 4.06 go to 4.1, 3.95 to 3.9, and the mid
    value 4.0, between two planes, to one of them (not 4.0, which selected parts of both)."""
    from sphve.analysis.post import lattice_plane

    rng = np.random.default_rng(1)
    y = 0.1 + 0.2 * np.arange(40) + rng.uniform(-0.02, 0.02, 40)
    assert lattice_plane(y, 4.04, 0.2) == pytest.approx(4.1, abs=0.005)
    assert lattice_plane(y, 4.06, 0.2) == pytest.approx(4.1, abs=0.005)
    assert lattice_plane(y, 3.95, 0.2) == pytest.approx(3.9, abs=0.005)
    assert min(abs(lattice_plane(y, 4.0, 0.2) - p) for p in (3.9, 4.1)) < 0.005


def test_slice_plot_takes_the_plane_to_a_lattice_plane(run_folder, tmp_path):
    """On the run (6 x 6 x 6 box, dx = 0.5: planes at 0.25 + 0.5 k) the default mid plane y = 3 lies between
    two lattice planes; the slice uses one of them and says which, and the fluid particles it takes lie on
    that plane only; an explicit y=3.1 is taken to 3.25 and z=2.9 to 2.75."""
    from sphve.analysis.post import slice_plot
    from sphve.core.state import FLUID
    from sphve.io.h5md import read_frame

    h5 = str(run_folder / "sphve.h5")
    field, _, lo, hi, where = slice_plot(h5, str(tmp_path / "y.png"))
    assert field == "trc" and where in ("y = 2.75", "y = 3.25") and lo <= hi
    d = read_frame(h5, -1)
    y = d["position"][d["species"] == FLUID, 1]
    plane = float(where.split("=")[1])
    taken = y[np.abs(y - plane) <= 0.25]
    assert len(taken) > 100 and np.abs(taken - plane).max() < 0.05  # one plane, not parts of two
    assert slice_plot(h5, str(tmp_path / "y2.png"), plane="y=3.1")[4] == "y = 3.25"
    assert slice_plot(h5, str(tmp_path / "z.png"), plane="z=2.9")[4] == "z = 2.75"


# 5. `sphve post --benchmark` on a runs glob

def test_benchmark_names_runs_skips_folders_without_one_and_reports_a_over_dx(run_folder, tmp_path, capsys):
    """`runs/x/` is named x (it was ""), a numba-cache folder and a missing path are skipped with one line
    each, and a/dx is the sphere radius over dx: 1.2 / 0.5 = 2.4 (it was 1/dx = 2)."""
    from sphve.analysis.paper_figures import benchmark_figure

    cache = run_folder.parent / "numba-cache"
    cache.mkdir(exist_ok=True)
    (cache / "index.nbi").write_text("not a run")
    missing = run_folder.parent / "missing"
    from mpi4py import MPI

    logs.configure(MPI.COMM_WORLD)
    capsys.readouterr()
    rows = benchmark_figure("rotation", [str(run_folder) + "/", str(cache) + "/", str(missing)],
                            str(tmp_path / "rotation.png"))
    out = capsys.readouterr().out.splitlines()
    assert [r["run"] for r in rows] == ["r1.2"] and rows[0]["a/dx"] == pytest.approx(2.4)
    assert [line for line in out if "skipped" in line] == [
        f"sphve post --benchmark rotation: skipped {cache}/: no sphve run in it (no .h5 file with the scene)",
        f"sphve post --benchmark rotation: skipped {missing}: no such file or folder"]


def test_benchmark_without_any_run_is_a_one_line_error(tmp_path, capsys):
    """Only folders without runs given: `sphve post --benchmark` exits 2 with one line naming them."""
    (tmp_path / "numba-cache").mkdir()
    with pytest.raises(SystemExit) as exc:
        main(["post", "--benchmark", "pair", str(tmp_path / "numba-cache"), "--png", str(tmp_path / "p.png")])
    err = capsys.readouterr().err.strip().splitlines()
    assert exc.value.code == 2 and len(err) == 1 and "no sphve run" in err[0] and "numba-cache" in err[0]


def test_local_launcher_keeps_its_kernel_cache_out_of_the_runs_glob(tmp_path):
    """jobs/local/benchmark.sh (with an mpiexec.openmpi that runs nothing) seeds runs/BENCH-SIZE/.numba-cache,
    a dot folder that `runs/BENCH-SIZE/*/` does not match, and moves an earlier numba-cache/ there."""
    fake = tmp_path / "bin"
    fake.mkdir()
    (fake / "mpiexec.openmpi").write_text("#!/bin/sh\nexit 0\n")
    (fake / "mpiexec.openmpi").chmod(0o755)
    old = tmp_path / "runs" / "rotation-small" / "numba-cache"
    old.mkdir(parents=True)
    (old / "kept").write_text("")
    env = dict(os.environ, PATH=f"{fake}:{os.environ['PATH']}")
    out = subprocess.run(["bash", "jobs/local/rotation.sh", "--out", str(tmp_path / "runs"), "newtonian"],
                         cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert "== " in out.stdout, out.stdout + out.stderr
    dirs = sorted(os.path.basename(os.path.normpath(p)) for p in glob.glob(f"{old.parent}/*/"))  # as a shell
    assert dirs == ["newtonian"] and (old.parent / ".numba-cache" / "kept").exists()


# 6. the job scripts' usage

#: every script one runs (jobs/slurm/benchmark.sh is sourced by the .sbatch files, with their arguments)
SCRIPTS = sorted([*(str(p.relative_to(ROOT)) for p in (ROOT / "jobs" / "local").glob("*.sh")),
                  *(str(p.relative_to(ROOT)) for p in (ROOT / "jobs" / "slurm").glob("*.sbatch")),
                  "jobs/slurm/scaling.sh"])
REQUIRED = ["jobs/local/benchmark.sh", "jobs/local/run.sh", "jobs/slurm/run.sbatch", "jobs/slurm/scaling.sh"]


def _guarded_env(tmp_path):
    """PATH with an mpiexec.openmpi, mpiexec, srun and sbatch that only leave a marker: whether a script ran
    anything."""
    fake = tmp_path / "bin"
    fake.mkdir()
    for name in ("mpiexec.openmpi", "mpiexec", "srun", "sbatch"):
        (fake / name).write_text(f"#!/bin/sh\ntouch {tmp_path}/ran\n")
        (fake / name).chmod(0o755)
    return dict(os.environ, PATH=f"{fake}:{os.environ['PATH']}", SLURM_NTASKS="2", SPHVE_RUNS=str(tmp_path))


@pytest.mark.parametrize("script", SCRIPTS)
def test_job_script_help_prints_the_usage_and_runs_nothing(script, tmp_path):
    """`bash SCRIPT --help` exits 0 with its usage line and header on stdout (the local launchers said
    "unknown option --help") and starts nothing."""
    out = subprocess.run(["bash", script, "--help"], cwd=ROOT, env=_guarded_env(tmp_path),
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and out.stderr == "", out.stderr
    assert out.stdout.startswith("usage: ") and len(out.stdout.splitlines()) > 2
    assert not (tmp_path / "ran").exists()


@pytest.mark.parametrize("script", REQUIRED)
def test_job_script_without_its_arguments_prints_a_clean_usage(script, tmp_path):
    """Without its required arguments a script prints one `usage: ...` line on stderr and exits 2 (it
    printed bash's "line 13: 1: usage: ...")."""
    out = subprocess.run(["bash", script], cwd=ROOT, env=_guarded_env(tmp_path), capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.startswith("usage: ") and len(out.stderr.splitlines()) == 1, out.stderr
    assert not (tmp_path / "ran").exists()
