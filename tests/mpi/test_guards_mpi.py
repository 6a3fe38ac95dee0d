"""An adapting dt keeps the 1-vs-N-rank equality (the decision uses the global max|a|), and a guard stops
every rank together (no rank left waiting)."""

import h5py
import numpy as np
import pytest
from mpi4py import MPI

from sphve.run.guards import GuardViolation
from sphve.run.runner import run_scene
from sphve.scene import load_scene
from sphve.validation.shortrange_cases import stiff_scene


def _pushed_pair():
    """Two spheres driven together by 100 times the squeeze force with neither lubrication nor repulsion
    nor guards: the fluid squeezed out between them accelerates until the acceleration limit falls below
    the sound one, and the automatic dt shrinks (three times in 400 steps on one rank)."""
    d, _ = stiff_scene("push")
    d["lubrication"] = {"enabled": False}
    d["guards"] = {"enabled": False}
    d["output"] = {"every": 1e9, "bodies_every": 0}
    return load_scene(d)


def _state(path):
    with h5py.File(path, "r") as f:
        rows = {k: ds[()] for k, ds in f["particles"].items()}
        head = dict(f.attrs)
        centre = f["spheres/centre"][()]
    order = np.argsort(rows["gid"])
    return {k: v[order] for k, v in rows.items()}, head, centre


@pytest.mark.mpi(min_size=2)
def test_adapting_dt_is_the_same_on_one_and_two_ranks(tmp_path_factory):
    world = MPI.COMM_WORLD
    base = world.bcast(str(tmp_path_factory.mktemp("adapt")) if world.rank == 0 else None)
    scene = _pushed_pair()
    sim, _, _ = run_scene(scene, world, out_dir=base + "/two", max_steps=120, log=False)
    if world.rank == 0:
        one, _, _ = run_scene(scene, MPI.COMM_SELF, out_dir=base + "/one", max_steps=120, log=False)
        a, ha, ca = _state(base + "/two/checkpoint.h5")
        b, hb, cb = _state(base + "/one/checkpoint.h5")
        assert ha["dt"] < 0.013888888888888888, "dt did not adapt: the test has no adaptation to check"
        assert ha["dt"] == hb["dt"] and ha["step"] == hb["step"] == 120 and ha["time"] == hb["time"]
        for k in ("x", "v"):
            assert np.max(np.abs(a[k] - b[k])) <= 1e-10 * np.max(np.abs(b[k])), k
        assert np.max(np.abs(ca - cb)) <= 1e-10 * np.max(np.abs(cb))
    world.Barrier()


@pytest.mark.mpi(min_size=2)
def test_a_guard_stops_every_rank(tmp_path_factory):
    """A NaN placed on one rank only: both ranks raise the same GuardViolation at the same step."""
    world = MPI.COMM_WORLD
    base = world.bcast(str(tmp_path_factory.mktemp("nan")) if world.rank == 0 else None)
    scene = load_scene({"domain": {"size": [0.5, 0.5, 1.0], "dx": 0.1},
                        "fluid": {"eta": 1.0, "c_s": 10.0, "body_force": [1.0, 0.0, 0.0]},
                        "walls": {"normal": "z"}, "time": {"t_end": 1.0, "max_steps": 5},
                        "output": {"every": 1e9}})
    import sphve.core.simulation as simulation

    original = simulation.Simulation.step

    def poisoned(self):
        original(self)
        if self.step_count == 3 and self.decomp.rank == 1 and len(self.p["v"]):
            self.p["v"][0, 0] = np.nan

    simulation.Simulation.step = poisoned
    try:
        with pytest.raises(GuardViolation) as exc:
            run_scene(scene, world, out_dir=base + "/g", log=False)
    finally:
        simulation.Simulation.step = original
    assert exc.value.guard == "non-finite" and exc.value.step == 3
    steps = world.allgather(exc.value.step)
    assert steps == [3] * world.size
    if world.rank == 0:
        with h5py.File(base + "/g/checkpoint-guard.h5", "r") as f:
            assert f.attrs["reason"] == "guard non-finite" and f.attrs["step"] == 3
    world.Barrier()
