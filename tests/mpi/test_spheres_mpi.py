"""Spheres across ranks (issue: spheres): 1 vs N ranks agree; boundary particles are never lost or doubled."""

import numpy as np
import pytest
from mpi4py import MPI

from sphve.bodies.rigid import quat_rotate
from sphve.core.simulation import Simulation
from sphve.core.state import SPHERE
from sphve.scene import load_scene
from sphve.validation.sphere_cases import rotation_scene, start_linear_shear


def _rotation_run(comm, steps):
    """The rotation case at a/dx = 4 in a 4a cube; the free sphere at x = L/2 is on the slab boundary."""
    scene = load_scene(rotation_scene(4, 4, name="rotation-1v2"))
    sim = Simulation(scene, comm)
    start_linear_shear(sim, 1.0, scene.domain.size[2])
    sim.initialise()
    for _ in range(steps):
        sim.step()
    return sim


@pytest.mark.mpi(min_size=2)
def test_rotation_case_one_vs_n_ranks_100_steps():
    """Sphere V and Omega after 100 steps agree to 1e-10 relative to the scales gamma a and gamma/2."""
    world = MPI.COMM_WORLD
    par = _rotation_run(world, 100)
    ser = _rotation_run(MPI.COMM_SELF, 100)
    xs = par.spheres.centre[0]
    assert par.decomp.size == world.size
    # the sphere straddles a rank boundary: boundary particles of sphere 0 are owned by more than one rank
    owners = world.allgather(int((par.p["kind"] == SPHERE).sum()))
    assert sum(1 for n in owners if n > 0) >= 2, owners
    gamma, a = 1.0, 1.0
    dv = np.max(np.abs(par.spheres.velocity - ser.spheres.velocity)) / (gamma * a)
    dw = np.max(np.abs(par.spheres.omega - ser.spheres.omega)) / (0.5 * gamma)
    if world.rank == 0:
        print(f"\n1 vs {world.size} ranks: Omega_y = {par.spheres.omega[0, 1]:.6f} vs "
              f"{ser.spheres.omega[0, 1]:.6f}, "
              f"dV/(gamma a) = {dv:.2e}, dOmega/(gamma/2) = {dw:.2e}, centre {xs}")
    assert dv <= 1e-10 and dw <= 1e-10
    assert par.spheres.omega[0, 1] > 0.2  # it did spin up (towards gamma/2 = 0.5)


@pytest.mark.mpi(min_size=2)
def test_moving_sphere_crosses_periodic_and_rank_boundaries_without_losing_particles():
    """A prescribed translating, spinning sphere moves its centre through x = L (a periodic boundary and, on
    2 slab ranks, a rank boundary): every boundary particle stays exactly once, where the body puts it."""
    world = MPI.COMM_WORLD
    L = 4.0
    scene = load_scene({"domain": {"size": [L, L, L], "dx": 0.25, "layout": "slab"},
                        "fluid": {"eta": 1.0, "c_s": 10.0},
                        "spheres": [{"centre": [L - 0.5, L / 2, L / 2], "radius": 1.0, "motion": "prescribed",
                                     "velocity": [5.0, 0.0, 0.0], "omega": [0.0, 0.0, 2.0]}],
                        "time": {"t_end": 1.0}})
    sim = Simulation(scene, world)
    n0 = sim.decomp.sum_int(int((sim.p["kind"] == SPHERE).sum()))
    for _ in range(40):
        sim.step()
        mask = sim.p["kind"] == SPHERE
        gids = np.concatenate(world.allgather(sim.p["gid"][mask]))
        assert len(gids) == n0 and len(np.unique(gids)) == n0
        # positions are the minimum image of R + rot(q) r0
        rel = sim.p["x"][mask] - sim.spheres.centre[0]
        rel -= L * np.round(rel / L)
        body_frame = sim.spheres.offsets_of(sim.p["gid"][mask])
        assert np.allclose(rel, quat_rotate(sim.spheres.quat[0], body_frame), atol=1e-12)
    travelled = 40 * sim.dt * 5.0
    assert travelled > 0.5 and sim.spheres.centre[0, 0] < L - 0.5  # it went through x = L and wrapped
