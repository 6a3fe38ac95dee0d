"""Total momentum of a periodic Oldroyd-B box is conserved to round-off (antisymmetric pair forces)."""

import numpy as np
import pytest
from mpi4py import MPI

from sphve.core.lattice import splitmix_uniform
from sphve.core.simulation import Simulation
from sphve.scene import load_scene

BOX = {"domain": {"size": [1.2, 1.2, 1.2], "dx": 0.1, "jitter": 0.2},  # splits in 3 slabs of r_cut
       "fluid": {"eta": 0.05, "beta": 0.5, "relaxation_time": 0.1, "c_s": 10.0},
       "time": {"t_end": 1.0}}


@pytest.mark.mpi(min_size=1)
def test_momentum_conserved_200_steps():
    comm = MPI.COMM_WORLD
    sim = Simulation(load_scene(BOX), comm)
    gid = sim.p["gid"]
    # random velocities (reproducible by particle id) plus a mean drift so that P0 is not ~0
    sim.p["v"][:] = 0.2 * np.stack([splitmix_uniform(3 * gid + d, 7) for d in range(3)], axis=1)
    sim.p["v"][:, 0] += 0.05

    def momentum():
        return sim.decomp.sum(sim.mass * sim.p["v"].sum(axis=0))

    p0 = momentum()
    for _ in range(200):
        sim.step()
    p1 = momentum()
    scale = sim.decomp.sum(np.array([sim.mass * np.abs(sim.p["v"]).sum()]))[0]
    rel = float(np.max(np.abs(p1 - p0)) / np.linalg.norm(p0))
    if comm.rank == 0:
        print(f"\n{comm.size} ranks: |P(200) - P(0)| / |P(0)| = {rel:.3e}; kinetic scale {scale:.3e}")
    assert rel <= 1e-12
    # the velocities did change (forces act): the test would be vacuous otherwise
    assert np.abs(sim.p["v"][:, 1]).max() > 0
