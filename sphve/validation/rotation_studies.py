"""Report-only sphere rotation studies of issue 11 (no analytic reference for the first; a named one for
the second), run by `python -m sphve.validation.rotation_studies` and quoted in docs/validation.md.

* ``viscoelastic``: a free sphere at mid-gap of an Oldroyd-B Couette cell at De = lambda gamma = 1,
  beta = 0.385 (the paper's Fig. 2 matrix), walls at -+3a (a 6a cube), Omega_y/(gamma/2) at t = 1 ... 5
  lambda. The literature the paper cites puts it near 0.8-0.9 at Wi = 1 (physics.md 9.2, memory-grade).
* ``corotation``: the velocity gradient of Eq. 5 next to a sphere in rigid co-rotation, for the two
  ``fluid.boundary_gradient`` choices.
* ``torque``: a sphere turning at a prescribed Omega in a quiescent Newtonian fluid in a periodic cube:
  the torque against Stokes' 8 pi eta a^3 Omega, at two box sizes, extrapolated linearly in
  phi = (4 pi/3)(a/L)^3 (the leading periodic correction of a cubic array of rotlets is O(phi)).
"""

import argparse
import json
import math
import time

import numpy as np

from ..core.simulation import Simulation
from ..run.loop import advance_guarded
from ..scene import load_scene
from .sphere_cases import rotation_scene, start_linear_shear


def viscoelastic(comm, model="sphve", res=4, box=6, De=1.0, beta=0.385, lambdas=5, re=0.05, ma=0.05,
                 overrides=()):
    """Omega_y/(gamma/2) of a free sphere in Oldroyd-B shear at t = 1 .. lambdas lambda (mean over the last
    quarter lambda before each), gamma = 1, lambda = De/gamma; ``overrides`` are scene KEY=VALUE strings."""
    gamma = 1.0
    lam = De / gamma
    d = rotation_scene(res, box, gamma, re, ma, name="sphere-rotation-oldroyd-b")
    d["model"] = model
    d["fluid"].update(beta=beta, relaxation_time=lam)
    d["time"]["t_end"] = lambdas * lam
    scene = load_scene(d, list(overrides))
    t0 = time.perf_counter()
    sim = Simulation(scene, comm)
    start_linear_shear(sim, gamma, scene.domain.size[2])
    sim.initialise()
    t_s, om = [], []

    def sample(sim):
        t_s.append(sim.t)
        om.append(sim.spheres.omega[0, 1] / (0.5 * gamma))

    advance_guarded(sim, scene.time.t_end, each=sample, every=5)
    t_s, om = np.array(t_s), np.array(om)
    at = {}
    for k in range(1, lambdas + 1):
        w = (t_s > (k - 0.25) * lam) & (t_s <= k * lam + 1e-9)
        at[f"{k}"] = float(om[w].mean())
    return {"study": "viscoelastic-rotation", "model": scene.model, "a/dx": res,
            "box": f"{box}a cube, walls at -+{box / 2}a",
            "De": De, "beta": beta, "Re": re, "Ma": ma, "omega_ratio_at_lambda": at,
            "n_particles": sim.n_total(), "n_of_kinds": sim.n_of_kinds(),
            "polymer": bool(scene.fluid.polymer), "steps": sim.step_count,
            "dt": sim.dt, "wall_s": round(time.perf_counter() - t0, 1), "ranks": sim.decomp.size}


def torque(comm, model="sphve", res=4, box=4, omega=0.1, re=0.05, t_end=4.0, arm=None):
    """Torque on a sphere (a = 1) turning at Omega about y in a quiescent periodic cube of side box a,
    over 8 pi eta a^3 Omega; Re = Omega a^2/nu; t_end in a^2/nu. The mean of the last 10% is reported with
    its change over the last 20% (``drift``)."""
    nu = omega / re
    L = float(box)
    d = {"name": "sphere-prescribed-rotation", "model": model,
         "domain": {"size": [L, L, L], "dx": 1.0 / res},
         "fluid": {"eta": nu, "c_s": 20 * omega},  # Ma = Omega a / c_s = 0.05
         "spheres": [{"centre": [L / 2] * 3, "radius": 1.0, "motion": "prescribed",
                      "omega": [0.0, omega, 0.0]}],
         "time": {"t_end": t_end / nu}}
    if arm is not None:
        d["spheres"][0]["torque_arm"] = arm
    scene = load_scene(d)
    t0 = time.perf_counter()
    sim = Simulation(scene, comm)
    sim.initialise()
    stokes = 8 * math.pi * nu * omega
    hist = []  # the fluid's torque on the sphere opposes Omega
    advance_guarded(sim, scene.time.t_end, each=lambda sim: hist.append(-sim.spheres.torque[0, 1] / stokes))
    hist = np.array(hist)
    n = len(hist)
    last = float(hist[int(0.9 * n):].mean())
    drift = float(abs(last / hist[int(0.8 * n)] - 1))
    phi = 4 * math.pi / 3 / L**3
    return {"study": "prescribed-rotation-torque", "model": model, "torque_arm": scene.spheres[0].torque_arm,
            "a/dx": res, "box": box, "phi": phi,
            "torque_ratio": last, "drift_last_20pct": drift, "t_end": f"{t_end} a^2/nu", "Re": re,
            "n_particles": sim.n_total(), "steps": sim.step_count,
            "wall_s": round(time.perf_counter() - t0, 1), "ranks": sim.decomp.size}


def corotation(comm, gradient="full", res=4, omega=1.0):
    """Fluid rotating rigidly with a prescribed sphere (periodic 8a cube, c = I, Oldroyd-B): the exact
    velocity gradient is the rotation tensor, so dc/dt = kappa + kappa^T = 0. Returns the largest
    |dc/dt| / Omega over the fluid particles within r_cut of the surface, with the boundary pairs' velocity
    difference in kappa taken as ``gradient`` ("full" v_A - v_B, or "rotation-free"), and the same over
    fluid particles that see no boundary particle and no periodic image (the lattice error alone)."""
    L = 8.0
    d = {"name": "corotation-gradient", "domain": {"size": [L] * 3, "dx": 1.0 / res},
         "fluid": {"eta": 1.0, "beta": 0.5, "relaxation_time": 1e6, "c_s": 20.0,
                   "boundary_gradient": gradient},
         "spheres": [{"centre": [L / 2] * 3, "radius": 1.0, "motion": "prescribed",
                      "omega": [0.0, omega, 0.0]}],
         "time": {"t_end": 1.0}}
    scene = load_scene(d)
    sim = Simulation(scene, comm)
    fl = sim.fluid_mask()
    r = sim.p["x"][fl] - L / 2
    sim.p["v"][fl] = np.cross([0.0, omega, 0.0], r)
    sim.evaluate_rates()
    fl = sim.fluid_mask()
    dist = np.linalg.norm(sim.p["x"][fl] - L / 2, axis=1) - 1.0
    near = dist < scene.domain.cutoff
    inner = np.all(np.abs(sim.p["x"][fl] - L / 2) < L / 2 - scene.domain.cutoff, axis=1)
    far = (dist > 1.5 * scene.domain.cutoff) & inner  # the fluid-only reference: lattice error alone
    cd = np.abs(sim.p["cdot"][fl])
    worst = sim.decomp.max(float(cd[near].max()) if near.any() else 0.0) / omega
    ref = sim.decomp.max(float(cd[far].max()) if far.any() else 0.0) / omega
    return {"study": "corotation-gradient", "boundary_gradient": gradient, "a/dx": res,
            "max_cdot_near_surface_over_omega": worst, "max_cdot_in_the_fluid_over_omega": ref}


def extrapolate(rows):
    """Linear extrapolation in phi of the torque ratio of two boxes at one resolution and model."""
    (p1, t1), (p2, t2) = sorted((r["phi"], r["torque_ratio"]) for r in rows)
    return t1 - p1 * (t2 - t1) / (p2 - p1)


def main(argv=None):
    from mpi4py import MPI

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("study", choices=["viscoelastic", "torque", "corotation"])
    ap.add_argument("--model", default="sphve")
    ap.add_argument("--res", type=int, nargs="+", default=[4])
    ap.add_argument("--box", type=int, nargs="+", default=None)
    ap.add_argument("--arm", default=None, help="spheres[0].torque_arm of the torque study (default: the "
                    "model's)")
    args = ap.parse_args(argv)
    comm = MPI.COMM_WORLD
    for res in args.res:
        if args.study == "viscoelastic":
            rows = [viscoelastic(comm, args.model, res)]
        elif args.study == "corotation":
            rows = [corotation(comm, g, res) for g in ("full", "rotation-free")]
        else:
            rows = [torque(comm, args.model, res, box, arm=args.arm) for box in (args.box or [4, 6])]
            if len(rows) == 2:
                for r in rows:
                    r["extrapolated_torque_ratio"] = extrapolate(rows)
        if comm.rank == 0:
            for r in rows:
                print(json.dumps(r), flush=True)


if __name__ == "__main__":
    main()
