"""Angular momentum of the pair forces, measured from the kernels' own outputs (issue 11).

An isolated blob of fluid (a ball of particles with random velocities in a periodic box wider than the
ball by more than 2 r_cut, so no pair crosses the periodic boundary and no image interacts) has no
external torque: the total internal torque sum_i m_i r_i x a_i must vanish if every pair force is central.
The paper's Hu-Adams viscous term and the pressure are central; Morris's full-vector viscous term and the
polymer term (tau_i/d_i^2 + tau_j/d_j^2) . e_ij are not. With a sphere at the blob's centre, the sphere's
torque (Eq. 7) closes the balance, and the residual measures the fluid-boundary pairs.

    python -m sphve.validation.angular      # the figures quoted in docs/validation.md
"""

import numpy as np

from ..core.lattice import splitmix_uniform
from ..core.simulation import Simulation
from ..core.state import FLUID, SPHERE
from ..scene import load_scene

BOX = 2.4  # periodic box side; the blob's radius 0.6 leaves 1.2 > 2 r_cut = 0.8 between images
BLOB = 0.6
DX = 0.1


def blob_scene(model="sphve", polymer=False, sphere=False, jitter=0.3, torque_arm=None):
    """The scene of an isolated blob (cut out after set-up by `blob_simulation`), optionally with a polymer
    and a free sphere of radius 0.3 at the centre (its torque_arm the model's unless given)."""
    fluid = {"eta": 0.5, "c_s": 10.0}
    if polymer:
        fluid.update(beta=0.5, relaxation_time=0.2)
    d = {"name": "angular-momentum-blob", "model": model,
         "domain": {"size": [BOX] * 3, "dx": DX, "jitter": jitter},
         "fluid": fluid, "time": {"t_end": 1.0}}
    if sphere:
        d["spheres"] = [{"centre": [BOX / 2] * 3, "radius": 0.3}]
        if torque_arm is not None:
            d["spheres"][0]["torque_arm"] = torque_arm
    return d


def _random(gid, seed, k):
    """k reproducible uniform(-1, 1) columns per particle id (independent of the rank count)."""
    return np.stack([splitmix_uniform(k * gid + m, seed) for m in range(k)], axis=1)


def blob_simulation(comm, model="sphve", polymer=False, sphere=False, shear=None, torque_arm=None):
    """A simulation holding only the blob's particles (and the sphere), with random velocities (or, with
    ``shear`` = gamma, u_x = gamma (z - z_c) plus a small random part) and, with a polymer, a random SPD
    conformation field; rates not yet evaluated."""
    sim = Simulation(load_scene(blob_scene(model, polymer, sphere, torque_arm=torque_arm)), comm)
    p = sim.p
    r = p["x"] - BOX / 2
    keep = (np.einsum("ij,ij->i", r, r) < BLOB**2) | (p["kind"] == SPHERE)
    sim.set_rows({k: a[keep] for k, a in p.items()})
    p = sim.p
    fluid = p["kind"] == FLUID
    u = 0.3 * _random(p["gid"], 11, 3)
    if shear is not None:
        u = 0.05 * u
        u[:, 0] += shear * (p["x"][:, 2] - BOX / 2)
    p["v"][fluid] = u[fluid]
    if polymer:
        a = 0.3 * _random(p["gid"], 13, 6)  # c = I + A A^T-like perturbation, SPD by construction
        m = np.zeros((len(a), 3, 3))
        m[:, [0, 0, 0, 1, 1, 2], [0, 1, 2, 1, 2, 2]] = a
        c = np.eye(3) + m @ np.transpose(m, (0, 2, 1))
        p["c"][:] = c[:, [0, 0, 0, 1, 1, 2], [0, 1, 2, 1, 2, 2]]
    return sim


def torque_residual(sim):
    """(|sum m r x a + T_sphere| / sum m |r| |a|, the scale) about the box centre, over all ranks, from the
    last rate evaluation (fluid accelerations and the spheres' Eq. 7 torques; the sphere sits at the
    centre, so its force has no arm)."""
    p = sim.p
    fluid = p["kind"] == FLUID
    r = p["x"][fluid] - BOX / 2
    f = sim.mass * p["a"][fluid]
    local = np.concatenate([np.cross(r, f).sum(axis=0),
                            [np.sum(np.linalg.norm(r, axis=1) * np.linalg.norm(f, axis=1))]])
    tot = sim.decomp.sum(local)
    torque, scale = tot[:3], tot[3]
    if sim.spheres is not None:
        torque = torque + sim.spheres.torque.sum(axis=0)
    return float(np.linalg.norm(torque) / scale), float(scale)


def polymer_residual(comm, model="sphve"):
    """The torque residual of the polymer term alone: rates with a random conformation field minus the
    rates of the same state at c = I (where tau = 0), matched by particle id."""
    sim = blob_simulation(comm, model, polymer=True)
    sim.evaluate_rates()
    a_full = dict(zip(sim.p["gid"].tolist(), sim.p["a"], strict=True))
    sim.p["c"][:] = [1.0, 0.0, 0.0, 1.0, 0.0, 1.0]
    sim.evaluate_rates()
    p = sim.p
    a_poly = np.array([a_full[g] for g in p["gid"].tolist()]).reshape(-1, 3) - p["a"]
    p["a"] = a_poly
    return torque_residual(sim)


def report(comm):
    """Every residual docs/validation.md quotes, as {label: (residual, scale)}."""
    out = {}
    for model in ("sphve", "paper", "morris"):
        sim = blob_simulation(comm, model)
        sim.evaluate_rates()
        out[f"{model}: Newtonian blob"] = torque_residual(sim)
    out["sphve: polymer term alone (random c)"] = polymer_residual(comm)
    for model in ("sphve", "paper", "morris"):
        sim = blob_simulation(comm, model, sphere=True, shear=1.0)
        sim.evaluate_rates()
        out[f"{model}: sheared blob around a sphere"] = torque_residual(sim)
    sim = blob_simulation(comm, "sphve", sphere=True, shear=1.0, torque_arm="boundary")
    sim.evaluate_rates()
    out["sphve, torque_arm boundary: sheared blob around a sphere"] = torque_residual(sim)
    return out


if __name__ == "__main__":
    from mpi4py import MPI

    world = MPI.COMM_WORLD
    for label, (res, scale) in report(world).items():
        if world.rank == 0:
            print(f"{label}: |sum m r x a + T| / sum m |r||a| = {res:.3e} (scale {scale:.3e})")
