"""Lubrication and repulsion on N ranks (issue 13): the replicated sphere state stays bit-identical on every
rank (each runs the same serial sweeps on the same Allreduce-summed forces), and the N-rank run equals the
1-rank run to 1e-10, with the solid-solid background pairs across the rank boundary."""

import numpy as np
import pytest
from mpi4py import MPI

from sphve.core.simulation import Simulation
from sphve.scene import load_scene
from sphve.validation.shortrange_cases import squeeze_scene

TAU = 25.0


def _run(comm, steps=40):
    d, _ = squeeze_scene(res=4, box=6, s0=0.15, force_factor=5.0)  # inside the lubrication range at once
    d["repulsion"] = {"force": 1.0, "tau": TAU}  # and inside the repulsion range (5/tau = 0.2) at once
    sim = Simulation(load_scene(d), comm)
    sr = next(t for t in sim.terms if hasattr(t, "sweeps"))
    gaps = []
    for _ in range(steps):
        sim.step()
        gaps.append(sr.take_min_gap())
    return sim, min(gaps)


@pytest.mark.mpi(min_size=2)
def test_sphere_state_bit_identical_across_ranks_and_equal_to_one_rank():
    world = MPI.COMM_WORLD
    par, gap = _run(world)
    s = par.spheres
    state = np.concatenate([s.centre.ravel(), s.velocity.ravel(), s.omega.ravel()])
    every = world.allgather(state)
    assert all(np.array_equal(every[0], other) for other in every[1:])  # bit for bit
    ser, _ = _run(MPI.COMM_SELF)
    t = ser.spheres
    ref = np.concatenate([t.centre.ravel(), t.velocity.ravel(), t.omega.ravel()])
    assert np.max(np.abs(state - ref)) <= 1e-10 * np.max(np.abs(ref))
    assert 0 < gap < 5.0 / TAU  # the pair was inside the repulsion range, without overlap
    # ... and the default model's solid-solid background pairs (fluid.boundary_pressure "balanced") acted
    assert par.coef.solid_p0d2 > 0 and par.spheres.near_other_solid(par.coef.r_cut, par.coef.walls).all()
