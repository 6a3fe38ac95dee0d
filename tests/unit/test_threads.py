"""The threaded kernels: the same steps on one and on two numba threads agree to round-off.

The serial suite runs on two worker processes of one thread each (scripts/run_tests.sh), so the pair
kernels' per-thread accumulators and their reduction are checked here, in child processes started with
NUMBA_NUM_THREADS = 1 and 2. Reference: the one-thread run of the same scene; two threads only change the
order of the floating-point sums, so positions and velocities after the steps agree to round-off (1e-12 of
their scale)."""

import os
import subprocess
import sys

import numpy as np
import pytest

CHILD = """
import sys
import numpy as np
from mpi4py import MPI
from sphve.core.simulation import Simulation
from sphve.scene import load_scene
sim = Simulation(load_scene(sys.argv[1]), MPI.COMM_SELF)
sim.initialise()
for _ in range(3):
    sim.step()
n = sim.n_owned
o = np.argsort(sim.p["gid"][:n])
parts = [sim.p["x"][:n][o], sim.p["v"][:n][o]] + ([sim.p["c"][:n][o]] if sim.polymer else [])
if sim.spheres is not None:
    parts += [sim.spheres.velocity, sim.spheres.omega]
np.save(sys.argv[2], np.concatenate([p.ravel() for p in parts]))
"""


def _state(scene, threads, path):
    # a smoke run's coarsening keeps the scene at a few thousand sites; its step cap is far off
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), SPHVE_SMOKE="1000", SPHVE_SMOKE_PARTICLES="6000")
    out = subprocess.run([sys.executable, "-c", CHILD, scene, str(path)], env=env, capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    return np.load(path)


@pytest.mark.parametrize("scene", ["sphere-in-shear", "suspension-rheology"])
def test_two_threads_match_one(scene, tmp_path):
    """Walls, a free sphere and the polymer (sphere-in-shear); Lees-Edwards images and twelve spheres with
    lubrication and repulsion (suspension-rheology)."""
    one = _state(scene, 1, tmp_path / "one.npy")
    two = _state(scene, 2, tmp_path / "two.npy")
    assert one.shape == two.shape
    scale = np.abs(one).max()
    print(f"{scene}: max |two - one| = {np.abs(two - one).max() / scale:.2e} of the scale")
    assert np.abs(two - one).max() <= 1e-12 * scale, np.abs(two - one).max() / scale
