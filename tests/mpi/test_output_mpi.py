"""2-rank output: the parallel H5MD file holds exactly what the ranks held, matches a 1-rank run, opens in
MDAnalysis; checkpoints continue a run bit for bit on the same rank count and to 1e-10 on another."""

import os

import h5py
import numpy as np
import pytest
from mpi4py import MPI

from sphve.io.h5md import ELEMENTS, parallel_hdf5_available, read_frame, read_spheres
from sphve.run.runner import particle_fields, run_scene
from sphve.scene import load_scene

SCENE = {"domain": {"size": [0.5, 0.5, 1.0], "dx": 1 / 12},
         "fluid": {"eta": 1.0, "beta": 0.5, "relaxation_time": 0.2, "c_s": 10.0},
         "walls": {"normal": "z", "velocity_low": [-1, 0, 0], "velocity_high": [1, 0, 0]},
         "time": {"t_end": 1.0, "max_steps": 10}, "output": {"every": 0.005}}
#: A sphere free to move and turn in Oldroyd-B shear between walls: every part of the state a restart
#: must carry (fluid rows and their rates, c, the rigid-body state, the clock).
SPHERE_SCENE = {"domain": {"size": [2.0, 2.0, 2.0], "dx": 0.2},
                "fluid": {"eta": 1.0, "beta": 0.5, "relaxation_time": 0.1, "c_s": 10.0},
                "walls": {"normal": "z", "velocity_low": [-1, 0, 0], "velocity_high": [1, 0, 0]},
                "spheres": [{"centre": [1.0, 1.0, 1.1], "radius": 0.45}],
                "time": {"t_end": 100.0}, "output": {"every_steps": 100, "every": 0}}


def _base(world, factory, name):
    return world.bcast(str(factory.mktemp(name)) if world.rank == 0 else None)


@pytest.mark.mpi(min_size=2)
def test_parallel_output_matches_serial(tmp_path_factory):
    world = MPI.COMM_WORLD
    base = _base(world, tmp_path_factory, "out")
    sc = load_scene(SCENE)
    run_scene(sc, world, out_dir=base + "/par", log=False)
    if world.rank == 0:
        run_scene(sc, MPI.COMM_SELF, out_dir=base + "/ser", log=False)
        a = read_frame(base + "/par/sphve.h5", -1)
        b = read_frame(base + "/ser/sphve.h5", -1)
        with h5py.File(base + "/par/sphve.h5", "r") as f:
            io = f["h5md/creator"].attrs["io"]
        # with parallel h5py every rank wrote its rows through the mpio driver (not a gather to rank 0)
        driver = "mpio" if parallel_hdf5_available() else "sec2"
        assert io == f"{driver}, {world.size} rank(s)", io
        assert a["step"] == b["step"] == 10
        assert np.array_equal(a["id"], b["id"]) and np.array_equal(a["species"], b["species"])
        for k in ("position", "velocity"):
            assert np.max(np.abs(a[k] - b[k])) <= 1e-10 * np.max(np.abs(b[k]))
    world.Barrier()


@pytest.mark.mpi(min_size=2)
def test_written_on_two_ranks_read_on_one(tmp_path_factory):
    """Every element of the last frame, read back by one process, equals what the ranks held, exactly
    (float64), and rows are in id order (the same particle on the same row in every frame)."""
    world = MPI.COMM_WORLD
    base = _base(world, tmp_path_factory, "rw")
    sim, path, _ = run_scene(load_scene(SCENE), world, out_dir=base, log=False)
    held = particle_fields(sim)
    gathered = {k: world.gather(a, root=0) for k, a in held.items()}
    if world.rank == 0:
        full = {k: np.concatenate(v) for k, v in gathered.items()}
        order = np.argsort(full["gid"])
        fr = read_frame(path, -1, tuple(ELEMENTS))
        assert fr["step"] == sim.step_count
        assert set(fr) - {"time", "step"} == set(ELEMENTS)
        for name, (key, _, _, _) in ELEMENTS.items():
            assert np.array_equal(fr[name], full[key][order]), name
        with h5py.File(path, "r") as f:
            ids = f["particles/all/id/value"][()]
            assert f["particles/all/position/value"].dtype == np.float64
        assert (np.diff(ids, axis=1) > 0).all() and (ids == ids[0]).all()
    world.Barrier()


@pytest.mark.mpi(min_size=2)
def test_sphere_observables_written_in_parallel(tmp_path_factory):
    """The per-body rows (position, velocity, angular velocity, orientation, force, torque) of a 2-rank
    run equal the 1-rank run's, row by row, in bodies.h5."""
    world = MPI.COMM_WORLD
    base = _base(world, tmp_path_factory, "sph")
    sc = load_scene({"domain": {"size": [3.0, 3.0, 3.0], "dx": 0.25}, "fluid": {"eta": 1.0, "c_s": 10.0},
                     "walls": {"normal": "z", "velocity_low": [-1, 0, 0], "velocity_high": [1, 0, 0]},
                     "spheres": [{"centre": [1.5, 1.5, 1.5], "radius": 0.6}],
                     "time": {"t_end": 1.0, "max_steps": 6}, "output": {"every": 0.005, "bodies_every": 2}})
    run_scene(sc, world, out_dir=base + "/par", log=False)
    if world.rank == 0:
        run_scene(sc, MPI.COMM_SELF, out_dir=base + "/ser", log=False)
        a, b = read_spheres(base + "/par/bodies.h5"), read_spheres(base + "/ser/bodies.h5")
        assert list(a["step"]) == [0, 2, 4, 6]
        assert a["position"].shape == (4, 1, 3)
        assert np.array_equal(a["step"], b["step"])
        for k in ("position", "velocity", "angular_velocity", "orientation", "force", "torque"):
            scale = max(np.max(np.abs(b[k])), 1e-300)
            assert np.max(np.abs(a[k] - b[k])) <= 1e-10 * scale, k
        assert np.abs(a["angular_velocity"][-1, 0, 1]) > 0  # the shear turned it
        # the rows are the state at their own step, not a later one
        assert not np.array_equal(a["position"][1], a["position"][3])
    world.Barrier()


def _checkpoint_rows(path):
    with h5py.File(path, "r") as f:
        rows = {k: ds[()] for k, ds in f["particles"].items()}
        spheres = {k: ds[()] for k, ds in f["spheres"].items()}
        head = dict(f.attrs)
    order = np.argsort(rows["gid"], kind="stable")
    return {k: v[order] for k, v in rows.items()}, rows, spheres, head


@pytest.mark.mpi(min_size=2)
def test_restart_continues_bit_for_bit(tmp_path_factory):
    """400 steps in one run, and 200 steps then a restart with --max-steps 400, end in the same state: bit
    for bit on the same rank count (every particle array in its row order, the sphere state, t, dt), and
    within 1e-10 (relative to each field's scale) when the restart runs on one rank instead of two."""
    world = MPI.COMM_WORLD
    base = _base(world, tmp_path_factory, "restart")
    sc = load_scene(SPHERE_SCENE)
    run_scene(sc, world, out_dir=base + "/full", max_steps=400, log=False)
    run_scene(sc, world, out_dir=base + "/half", max_steps=200, log=False)
    ck = base + "/half/checkpoint.h5"
    if world.rank == 0:
        # another rank count: one process continues the 2-rank checkpoint into a new folder
        run_scene(sc, MPI.COMM_SELF, out_dir=base + "/one", max_steps=400, log=False, restart=ck)
    world.Barrier()
    run_scene(sc, world, out_dir=base + "/half", max_steps=400, log=False, restart=ck)
    if world.rank == 0:
        full_sorted, full_rows, full_sph, full_head = _checkpoint_rows(base + "/full/checkpoint.h5")
        half_sorted, half_rows, half_sph, half_head = _checkpoint_rows(base + "/half/checkpoint.h5")
        one_sorted, _, one_sph, one_head = _checkpoint_rows(base + "/one/checkpoint.h5")
        assert full_head["step"] == half_head["step"] == one_head["step"] == 400
        assert full_head["time"] == half_head["time"] and full_head["dt"] == half_head["dt"]
        for k in full_rows:  # same rank count: identical arrays, row order included
            assert np.array_equal(full_rows[k], half_rows[k]), k
        for k in full_sph:
            assert np.array_equal(full_sph[k], half_sph[k]), k
        worst = {}
        for k in full_sorted:
            scale = max(float(np.max(np.abs(full_sorted[k]))), 1e-300)
            worst[k] = float(np.max(np.abs(one_sorted[k].astype(float) - full_sorted[k]))) / scale
        for k in full_sph:
            scale = max(float(np.max(np.abs(full_sph[k]))), 1e-300)
            worst["sphere " + k] = float(np.max(np.abs(one_sph[k] - full_sph[k]))) / scale
        print("restart on 1 rank vs 2: worst relative differences", worst)
        assert max(worst.values()) <= 1e-10, worst
        moved = np.max(np.abs(full_sph["centre"] - np.array([[1.0, 1.0, 1.1]])))
        assert moved > 1e-4  # the sphere moved: the comparison is not of a state at rest
        # the continued particle file: frames at steps 0..400 every 100, each once, frames in id order
        with h5py.File(base + "/half/sphve.h5", "r") as f:
            assert list(f["particles/all/id/step"][()]) == [0, 100, 200, 300, 400]
        a, b = read_frame(base + "/half/sphve.h5", -1), read_frame(base + "/full/sphve.h5", -1)
        assert np.array_equal(a["position"], b["position"])
        rows_half, rows_full = read_spheres(base + "/half/bodies.h5"), read_spheres(base + "/full/bodies.h5")
        assert np.array_equal(rows_half["step"], rows_full["step"])
        assert np.array_equal(rows_half["position"], rows_full["position"])
    world.Barrier()


@pytest.mark.mpi(min_size=2)
def test_mdanalysis_reads_the_parallel_file(tmp_path_factory):
    """MDAnalysis's H5MD reader (an independent client) opens a 2-rank file: every frame's positions equal
    `read_frame`'s (to float32, MDAnalysis's precision), with the box edges and times."""
    mda_h5md = pytest.importorskip("MDAnalysis.coordinates.H5MD")
    world = MPI.COMM_WORLD
    base = _base(world, tmp_path_factory, "mda")
    _, path, _ = run_scene(load_scene(SCENE), world, out_dir=base, log=False)
    if world.rank == 0:
        reader = mda_h5md.H5MDReader(path, convert_units=False)
        with h5py.File(path, "r") as f:
            n_frames = f["particles/all/position/value"].shape[0]
            edges = f["particles/all/box/edges/value"][()]
        assert reader.n_frames == n_frames >= 3
        for k, ts in enumerate(reader):
            fr = read_frame(path, k)
            assert ts.n_atoms == len(fr["id"])
            assert np.allclose(ts.positions, fr["position"], rtol=0, atol=1e-6 * 1.5)
            assert np.isclose(ts.time, fr["time"])
            assert np.allclose(ts.dimensions[:3], edges[k]) and edges[k][0] == 0.5
        reader.close()
    world.Barrier()


@pytest.mark.mpi(min_size=2)
def test_without_parallel_h5py_rows_are_gathered_with_one_warning(tmp_path_factory, monkeypatch):
    """Where h5py has no MPI, several ranks gather their rows to rank 0 and say so once (never silently);
    the file holds the same rows."""
    import sphve.io.h5md as h5md

    world = MPI.COMM_WORLD
    base = _base(world, tmp_path_factory, "fallback")
    monkeypatch.setattr(h5md, "parallel_hdf5_available", lambda: False)
    monkeypatch.setattr(h5md, "_warned_serial", False)
    with pytest.warns(RuntimeWarning, match="gathered to rank 0") as record:
        run_scene(load_scene(SCENE), world, out_dir=base + "/g", log=False)
    assert sum("gathered to rank 0" in str(w.message) for w in record) == 1
    if world.rank == 0:
        with h5py.File(base + "/g/sphve.h5", "r") as f:
            assert f["h5md/creator"].attrs["io"] == f"sec2, {world.size} rank(s)"
        assert os.path.exists(base + "/g/sphve.xmf")
        assert len(read_frame(base + "/g/sphve.h5", -1)["id"]) > 0
    world.Barrier()
