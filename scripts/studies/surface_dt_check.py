"""Does the automatic dt hold next to uncapped no-slip surfaces? (issue 11)

Without the 0.5 cap the artificial velocity factor beta = 1 + d_B/max(d_A, dx/2) reaches ~10 for the
deepest wall layer, which stiffens the viscous term next to a surface. This runs a channel and a sphere
case of about 20,000 particles each for 10^4 steps at the automatic dt (set by the viscous limit) and
prints, every 1,000 steps, the largest fluid speed, the largest density error and whether any fluid
particle has crossed a solid surface; a final JSON line per case.

    NUMBA_NUM_THREADS=1 mpiexec -n 2 .venv/bin/python scripts/studies/surface_dt_check.py \\
        [--steps N] [--dt-factor F]
"""

import argparse
import json
import time

import numpy as np
from mpi4py import MPI

from sphve.core.simulation import Simulation
from sphve.scene import load_scene
from sphve.validation.sphere_cases import rotation_scene, start_linear_shear


def channel(model):
    """Newtonian body-force channel, L/dx = 40, periodic over 18 dx x 18 dx (16,200 particles)."""
    nz, w = 40, 18
    dx = 1.0 / nz
    return {"name": "channel-dt-check", "model": model, "domain": {"size": [w * dx, w * dx, 1.0], "dx": dx},
            "fluid": {"eta": 1.0, "c_s": 20.0, "body_force": [8.0, 0, 0]}, "walls": {"normal": "z"},
            "time": {"t_end": 10.0}}


def sphere(model):
    """Free sphere at mid-gap of a Newtonian Couette cell, a/dx = 5, 5a cube (about 21,000 particles)."""
    d = rotation_scene(5, 5, name="sphere-dt-check")
    d["model"] = model
    d["time"]["t_end"] = 10.0
    return d


def run(name, data, comm, steps, dt_factor):
    scene = load_scene(data)
    sim = Simulation(scene, comm)
    if name == "sphere":
        start_linear_shear(sim, 1.0, scene.domain.size[2])
    sim.initialise()
    limit = sim.dt
    sim.set_dt(dt_factor * limit)
    rho = scene.fluid.rho
    H = scene.domain.size[2]
    t0 = time.perf_counter()
    worst = {"max_speed": 0.0, "max_density_error": 0.0, "crossed": 0, "nan": False}
    for k in range(1, steps + 1):
        sim.step()
        if k % 1000 == 0 or k == steps:
            fl = sim.fluid_mask()
            v = sim.p["v"][fl]
            z = sim.p["x"][fl, 2]
            rho_i = sim.mass * sim.p["d"][fl]
            crossed = int(np.sum((z < 0) | (z > H)))
            if sim.spheres is not None:
                r = np.linalg.norm(sim.p["x"][fl] - sim.spheres.centre[0], axis=1)
                crossed += int(np.sum(r < scene.spheres[0].radius))
            some = len(v) > 0
            loc = [np.abs(v).max() if some else 0.0, np.abs(rho_i / rho - 1).max() if some else 0.0,
                   float(not np.all(np.isfinite(v)))]
            g = [sim.decomp.max(float(value)) for value in loc]
            n_cross = sim.decomp.sum_int(crossed)
            worst["max_speed"] = max(worst["max_speed"], float(g[0]))
            worst["max_density_error"] = max(worst["max_density_error"], float(g[1]))
            worst["crossed"] = max(worst["crossed"], n_cross)
            worst["nan"] = worst["nan"] or bool(g[2])
            if comm.rank == 0:
                extra = ""
                if sim.spheres is not None:
                    extra = f"  Omega_y/(gamma/2) = {sim.spheres.omega[0, 1] / 0.5:.4f}"
                print(f"{name} step {k}: max |v| {g[0]:.4g}, max |rho/rho0 - 1| {g[1]:.3e}, "
                      f"crossed {n_cross}{extra}", flush=True)
    out = {"case": name, "model": scene.model, "n_particles": sim.n_total(), "steps": steps, "dt": sim.dt,
           "dt_limit": sim.timestep.binding, "dt_factor": dt_factor, "limits": sim.timestep.limits,
           "wall_s": round(time.perf_counter() - t0, 1), **worst,
           "stable": bool(not worst["nan"] and worst["crossed"] == 0 and worst["max_density_error"] < 0.05)}
    if sim.spheres is not None:
        out["omega_ratio"] = float(sim.spheres.omega[0, 1] / 0.5)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=10_000)
    ap.add_argument("--dt-factor", type=float, default=1.0, help="dt as a multiple of the automatic one")
    ap.add_argument("--model", default="sphve")
    ap.add_argument("--cases", default="channel,sphere")
    args = ap.parse_args()
    comm = MPI.COMM_WORLD
    for name in args.cases.split(","):
        scene = {"channel": channel, "sphere": sphere}[name](args.model)
        res = run(name, scene, comm, args.steps, args.dt_factor)
        if comm.rank == 0:
            print(json.dumps(res), flush=True)


if __name__ == "__main__":
    main()
