"""Output files: writers on triggers, the XDMF sidecar, the per-body file, `sphve post`, and the kill and
signal behaviour of a real `sphve run` process (SIGKILL leaves every complete frame readable and a
checkpoint to restart from; SIGTERM and SIGUSR1 checkpoint first)."""

import os
import random
import signal
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from sphve.cli import main
from sphve.io import kill_loop  # the kill loop and its process helpers
from sphve.io.checkpoint import read_header
from sphve.io.h5md import read_frame, read_observables
from sphve.io.xdmf import sidecar_path

SMALL = kill_loop.SMALL


def _frames(path):
    return kill_loop.frames(path)


def test_writers_on_triggers(tmp_path):
    """The main writer every 4 steps (its time cadence 100 never due), an extra float32 positions-only
    file every 3 steps ([[writers]]), the per-body rows every 2 steps: each on its own cadence, and each
    file with the final frame."""
    from mpi4py import MPI

    from sphve.run.runner import run_scene
    from sphve.scene import load_scene, scene_to_dict

    data = scene_to_dict(load_scene("couette-startup"))
    data["writers"] = [{"file": "pos32.h5", "every_steps": 3, "fields": ["position"], "precision": "float32"}]
    scene = load_scene(data, ["output.every=100", "output.every_steps=4", "output.bodies_every=2"])
    run_scene(scene, MPI.COMM_SELF, out_dir=str(tmp_path), max_steps=10, log=False)
    assert _frames(tmp_path / "sphve.h5") == [0, 4, 8, 10]
    assert _frames(tmp_path / "pos32.h5") == [0, 3, 6, 9, 10]
    with h5py.File(tmp_path / "pos32.h5", "r") as f:
        assert set(f["particles/all"]) == {"box", "position", "id"}
        assert f["particles/all/position/value"].dtype == np.float32
    obs = read_observables(tmp_path / "bodies.h5")
    assert list(obs["step"]) == [0, 2, 4, 6, 8, 10]
    assert obs["walls/force"].shape == (6, 2, 3) and obs["kinetic_energy"][0] == 0.0
    assert obs["kinetic_energy"][-1] > 0 and (obs["min_conformation_eigenvalue"] > 0).all()
    # the moving (high) wall drags the fluid: the fluid pulls it back (-x); the pressure pushes the walls out
    f_high = obs["walls/force"][-1, 1]
    assert f_high[0] < 0 and f_high[2] > 0 and obs["walls/force"][-1, 0, 2] < 0
    a = read_frame(tmp_path / "sphve.h5", -1)["position"]
    b = read_frame(tmp_path / "pos32.h5", -1)["position"]
    assert np.allclose(a, b, rtol=1e-7) and not np.array_equal(a, b)  # float32: rounded, not equal


def test_xdmf_sidecar_matches_the_hdf5_shapes(tmp_path):
    """Every DataItem of the sidecar names an existing dataset of the stated shape and number type, one
    grid per frame with the frame's time (what ParaView's XDMF reader relies on)."""
    assert main(["run", "couette-startup", "--out", str(tmp_path), "--max-steps", "6",
                 "--set", "output.every_steps=3", "--set", "output.every=100"]) == 0
    index = tmp_path / "sphve.h5"
    root = ET.parse(sidecar_path(str(index))).getroot()
    grids = root.findall("./Domain/Grid/Grid")
    with h5py.File(index, "r") as f:
        times = f["particles/all/id/time"][()]
        n = f["particles/all/id/value"].shape[1]
    assert len(grids) == len(times) == 3
    names = set()
    for grid, t in zip(grids, times, strict=True):
        assert float(grid.find("Time").get("Value")) == t
        assert int(grid.find("Topology").get("NumberOfElements")) == n
        for item in grid.iter("DataItem"):
            file, _, dset = item.text.partition(":")
            with h5py.File(tmp_path / file, "r") as g:
                ds = g[dset]
                dims = tuple(int(v) for v in item.get("Dimensions").split())
                assert ds.shape == dims, (item.text, ds.shape, dims)
                assert int(item.get("Precision")) == ds.dtype.itemsize
                want = "Float" if ds.dtype.kind == "f" else "Char" if ds.dtype.itemsize == 1 else "Int"
                assert item.get("NumberType") == want  # XDMF's names: Char is a 1-byte integer
        names |= {a.get("Name") for a in grid.iter("Attribute")}
    assert {"velocity", "species", "Tr(c)"} <= names


def test_post_writes_csv_and_plots(tmp_path, capsys):
    """`sphve post` on a sphere run: the per-body CSV (one line per row and sphere), the trajectory plot and
    a Tr(c) slice; --frame and --plane pick the slice."""
    out = tmp_path / "run"
    assert main(["run", "sphere-in-shear", "--out", str(out), "--max-steps", "4", "--set",
                 "output.bodies_every=2", "--set", "output.every=100", "--set", "domain.dx=0.5"]) == 0
    capsys.readouterr()
    assert main(["post", str(out / "sphve.h5")]) == 0
    log = capsys.readouterr().out
    assert "sphve-bodies.csv (3 lines)" in log and "trajectories.png (1 spheres)" in log
    lines = (out / "sphve-bodies.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert header[:3] == ["step", "time", "kinetic_energy"] and "tz" in header and len(lines) == 4
    obs = read_observables(out / "bodies.h5")
    assert float(lines[-1].split(",")[header.index("wy")]) == obs["spheres/angular_velocity"][-1, 0, 1]
    for png in ("sphve-trajectories.png", "sphve-slice.png"):
        assert (out / png).stat().st_size > 10_000
    assert main(["post", str(out / "sphve.h5"), "--slice", str(tmp_path / "u.png"), "--field", "speed",
                 "--plane", "x=2.0", "--frame", "0"]) == 0
    log = capsys.readouterr().out  # x = 2.0 lies between the lattice planes 1.75 and 2.25: one is used
    assert "speed on the lattice plane x = " in log and "nearest --plane x=2.0, at t = 0:" in log
    with pytest.raises(SystemExit) as exc:
        main(["post", str(out / "sphve.h5"), "--slice", str(tmp_path / "v.png"), "--plane", "w=1"])
    assert exc.value.code == 2


@pytest.mark.parametrize("ranks", [1, pytest.param(2, marks=pytest.mark.skipif(kill_loop.MPIEXEC is None,
                                                                                 reason="needs mpiexec"))])
def test_sigkill_leaves_every_complete_frame_and_a_checkpoint(tmp_path, ranks):
    """SIGKILL of the launcher and every rank at random moments of a run writing a frame every 2 steps and
    a checkpoint every 4 steps: every time, the index opens and holds every frame before the kill (each
    reads completely), and the checkpoint restarts and continues the files (sphve/io/kill_loop.py, whose
    10-kill loop is in docs/output.md)."""
    rng = random.Random(1234 + ranks)
    kills = [kill_loop.kill_trial(tmp_path / f"k{trial}", ranks, rng) for trial in range(2)]
    print(f"{ranks} rank(s): {kills}")
    assert all(k["frames"] >= 3 for k in kills)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGUSR1])
def test_signal_writes_a_checkpoint_then_stops(tmp_path, sig):
    """SIGTERM (a batch limit) or SIGUSR1 (Slurm's --signal warning): the run checkpoints at the next step,
    writes its last frame, says how to continue, and exits with 128 + the signal number."""
    out = tmp_path / "sig"
    proc = kill_loop.start(["run", *SMALL, "--out", str(out), "--set", "output.every_steps=5", "--set",
                            "output.every=1000"])
    kill_loop.wait_for_frames(out / "sphve.h5", 2, proc)
    os.kill(proc.pid, sig)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 128 + sig, stderr
    head = read_header(str(out / "checkpoint.h5"))
    assert head["reason"] == signal.Signals(sig).name
    assert _frames(out / "sphve.h5")[-1] == head["step"]  # the last frame is the checkpoint's state
    assert f"stopped by {signal.Signals(sig).name} at step {head['step']}" in stdout
    assert "sphve run --restart" in stdout


def test_sigusr1_on_two_ranks_through_mpiexec(tmp_path):
    """mpiexec forwards SIGUSR1 to every rank; the ranks combine it at the next step and checkpoint
    together (Slurm's `--signal=USR1@T` in jobs/)."""
    if kill_loop.MPIEXEC is None:
        pytest.skip("needs mpiexec")
    out = tmp_path / "usr1"
    proc = kill_loop.start(["run", *SMALL, "--out", str(out), "--set", "output.every_steps=5", "--set",
                            "output.every=1000"], ranks=2)
    kill_loop.wait_for_frames(out / "sphve.h5", 2, proc)
    os.kill(proc.pid, signal.SIGUSR1)  # to mpiexec only
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGUSR1, stderr
    head = read_header(str(out / "checkpoint.h5"))
    assert head["reason"] == "SIGUSR1" and head["ranks"] == 2
