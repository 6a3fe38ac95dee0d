"""Validation cases with rigid spheres (issue: spheres): rotation in shear, periodic-array drag, settling.

All three are Newtonian Stokes-flow checks (Re <= 0.05) against reference numbers in physics.md 8.4/8.6.
Lengths are in units of the sphere radius a = 1 (so dx = 1/res); rho = 1.
"""

import math
import time

import numpy as np

from ..core.simulation import Simulation
from ..run.loop import advance_guarded
from ..scene import load_scene
from . import analytic
from .report import bind_case, case_result


def _fluid_mean_velocity(sim):
    """Sum of the fluid velocities and the fluid particle count, over all ranks: (sum v (3,), n)."""
    m = sim.fluid_mask()
    tot = sim.decomp.sum(np.concatenate([sim.p["v"][m].sum(axis=0), [m.sum()]]))
    return tot[:3], tot[3]


# --- sphere-rotation-newtonian --------------------------------------------------------------------------

# tol_quick: the quick form's own, a/dx = 4 in a 6a box for half the time: 3% covers the confinement at
# 2a/H = 1/3 and the shorter run (tests/validation/test_quick.py); lateral_tol holds for both forms
ROTATION = dict(res=5, box=8, res_quick=4, box_quick=6, gamma=1.0, re=0.05, ma=0.05, t_end=2.0,
                t_end_quick=1.0, tol=0.01, tol_quick=0.03, lateral_tol=0.01)


def rotation_scene(res, box, gamma=1.0, re=0.05, ma=0.05, t_end=2.0, name="sphere-rotation-newtonian",
                   centre=None):
    """Couette cell of side box*a, walls normal to z at -+V along x (gamma = 2V/H), free sphere at the centre.

    Time in units of a^2/nu: eta = rho gamma a^2 / Re; c_s = V / Ma.
    """
    H = float(box)
    V = 0.5 * gamma * H
    eta = gamma / re
    return {
        "name": name,
        "domain": {"size": [H, H, H], "dx": 1.0 / res},
        "fluid": {"eta": eta, "c_s": V / ma},
        "walls": {"normal": "z", "velocity_low": [-V, 0, 0], "velocity_high": [V, 0, 0]},
        "spheres": [{"centre": centre or [H / 2, H / 2, H / 2], "radius": 1.0}],
        "time": {"t_end": t_end * 1.0 / eta},
    }


def start_linear_shear(sim, gamma, H):
    """Give the fluid the undisturbed Couette profile u_x = gamma (z - H/2)."""
    fl = sim.fluid_mask()
    sim.p["v"][fl, 0] = gamma * (sim.p["x"][fl, 2] - 0.5 * H)


def _rotation(case, comm, quick, overrides, res=None):
    """Free neutrally buoyant sphere at mid-gap: Omega_y -> gamma/2 (physics.md 8.6), lateral force ~ 0.

    Started from the linear profile with the sphere at rest; Omega is averaged over the last quarter of
    the run (sampled every 10 steps). The tolerance covers the confinement correction of a sphere between
    walls 2a/H apart (< 1% expected at 2a/H = 0.2-0.33, physics.md 8.6) and the inertia one (< 0.2%).
    """
    p = ROTATION
    level, box = (p["res_quick"], p["box_quick"]) if quick else (p["res"], p["box"])
    res = res or level  # `sphve study` sets the resolution a/dx
    t_end = p["t_end_quick"] if quick else p["t_end"]
    tol = p["tol_quick"] if quick else p["tol"]
    scene = load_scene(rotation_scene(res, box, p["gamma"], p["re"], p["ma"], t_end, case), overrides)
    t0 = time.perf_counter()
    sim = Simulation(scene, comm)
    start_linear_shear(sim, p["gamma"], scene.domain.size[2])
    sim.initialise()
    nsteps = math.ceil(scene.time.t_end / sim.dt - 1e-9)
    samples = []

    def sample(sim):  # the last quarter, every 10 steps
        if sim.step_count >= 0.75 * nsteps:
            s = sim.spheres
            samples.append(np.concatenate([s.omega[0], s.force[0]]))

    advance_guarded(sim, scene.time.t_end, each=sample, every=10)
    samples = np.array(samples)
    gamma = p["gamma"]
    omega_ratio = samples[:, 1].mean() / (0.5 * gamma)
    eta = scene.fluid.eta
    stokes = 6 * math.pi * eta * 1.0 * (0.5 * gamma * 1.0)  # 6 pi eta a (gamma a / 2): force scale
    lateral = float(np.abs(samples[:, 3:6].mean(axis=0)).max() / stokes)
    err = abs(omega_ratio - 1.0)
    params = {"Re": p["re"], "Ma": p["ma"], "resolution": f"a/dx = {res}", "box": f"{box}a cube",
              "confinement 2a/H": 2 / box, "t_end": f"{t_end} a^2/nu",
              "reference": "Omega_y = gamma/2 (free sphere, Stokes flow, physics.md 8.6)"}
    extra = {"omega_ratio": float(omega_ratio), "omega_ratio_std": float(samples[:, 1].std() / (0.5 * gamma)),
             "omega_other": float(np.abs(samples[:, [0, 2]]).max() / (0.5 * gamma)),
             "lateral_force": lateral, "lateral_force_scale": "6 pi eta a (gamma a/2)"}
    return case_result(case, "|Omega_y / (gamma/2) - 1|", err, tol, sim, t0, params, extra,
                       checks=lateral <= p["lateral_tol"])


# --- periodic-array-drag and sphere-settling ------------------------------------------------------------

# cells per box side at a/dx ~ 5, 7.5 and 10 for each phi, and the tolerance at each level (issue 11).
# The quick form is one run of the full form's matrix (phi = 0.125 at a/dx ~ 5), judged by its level's own
# tolerance tols[0] (4%), as in the full form (tests/validation/test_quick.py)
DRAG = dict(phis=(0.064, 0.125), levels={0.064: (20, 30, 40), 0.125: (16, 24, 32)}, tols=(0.04, 0.02, 0.02),
            quick_phi=0.125, quick_cells=16, U=0.05, ma=0.01, t_end=0.45, t_end_quick=0.3)


def array_scene(phi, cells, name, motion="fixed", U=0.05, ma=0.02, t_end=0.3):
    """Periodic cube of side L = cells dx holding one sphere of radius a = 1 at volume fraction phi.

    eta = rho = 1; the fluid body force (fixed sphere) or the sphere force (settling) is set from the
    reference K so that the superficial velocity is about U (Re = U a / nu = U). t_end in units of L^2/nu.
    """
    L = (4.0 * math.pi / (3.0 * phi)) ** (1.0 / 3.0)
    dx = L / cells
    K = analytic.cubic_array_drag(phi)
    G = 6.0 * math.pi * K * U / L**3  # eta = a = 1: the mean pressure gradient of Zick & Homsy's F = G L^3
    sphere = {"centre": [L / 2, L / 2, L / 2], "radius": 1.0, "motion": motion}
    fluid = {"eta": 1.0, "c_s": U / ma}
    if motion == "fixed":
        fluid["body_force"] = [G, 0.0, 0.0]  # rho g = G
    else:
        sphere["force"] = [G * L**3 * (1.0 - phi), 0.0, 0.0]
        fluid["body_force"] = [-G, 0.0, 0.0]  # Hasimoto: the fluid carries the back-flow force
    return {
        "name": name,
        "domain": {"size": [dx * cells] * 3, "dx": dx},
        "fluid": fluid,
        "spheres": [sphere],
        "time": {"t_end": t_end * L * L},
    }


def _superficial(sim, L):
    """Superficial velocity (1/L^3) sum_fluid v_i dx^3 along x, over all ranks."""
    s, _ = _fluid_mean_velocity(sim)
    return s[0] * sim.dx**3 / L**3


def drag_run(case, comm, phi, cells, overrides, t_end):
    """One fixed-sphere run: K = F_x / ((1 - phi) 6 pi eta a U) from the SPH sphere force and the
    superficial velocity.

    Zick & Homsy's F is the total force G L^3 that a mean pressure gradient G puts on each sphere. A body
    force on the fluid alone is that flow with G = rho g, but the sphere then carries only rho g V_fluid
    = (1 - phi) G L^3: the part G V_sphere that the mean pressure gradient would put on the sphere's own
    volume is missing, hence the 1/(1 - phi) (docs/validation.md; zick_homsy_ib.py checks it).
    """
    p = DRAG
    scene = load_scene(array_scene(phi, cells, case, "fixed", p["U"], p["ma"], t_end), overrides)
    t0 = time.perf_counter()
    sim = Simulation(scene, comm)
    sim.initialise()
    L = scene.domain.size[0]
    history = []
    for frac in (0.8, 0.9, 1.0):
        advance_guarded(sim, frac * scene.time.t_end)
        U = _superficial(sim, L)
        history.append(sim.spheres.force[0, 0] / ((1.0 - phi) * 6 * math.pi * U))
    _, n_fluid = _fluid_mean_velocity(sim)
    body = scene.fluid.body_force[0] * n_fluid * sim.mass
    K_ref = analytic.cubic_array_drag(phi)
    return sim, {"phi": phi, "L/dx": cells, "a/dx": round(1.0 / sim.dx, 3), "K": history[-1], "K_ref": K_ref,
                 "error": abs(history[-1] / K_ref - 1), "signed_error": history[-1] / K_ref - 1,
                 "K_drift_last_20pct": abs(history[-1] / history[0] - 1),
                 "force_balance": float(sim.spheres.force[0, 0] / body), "Re": float(U),
                 "n_particles": sim.n_total(), "steps": sim.step_count,
                 "wall_s": round(time.perf_counter() - t0, 3)}


def _array_drag(case, comm, quick, overrides):
    """Fixed sphere in a periodic cube, fluid driven by a body force: K vs Zick & Homsy (physics.md 8.4).

    Run at two volume fractions, each at a/dx ~ 5, 7.5 and 10 (the quick form: phi = 0.125 at 5). Every run
    has its level's tolerance (4% at a/dx ~ 5, 2% finer); the case's error is the largest error divided by
    its tolerance, times the coarse tolerance, so it passes exactly when every run does.
    """
    p = DRAG
    t0 = time.perf_counter()
    runs = []
    plan = ([(p["quick_phi"], p["quick_cells"], p["tols"][0], p["t_end_quick"])] if quick else
            [(phi, cells, tol, p["t_end"]) for phi in p["phis"]
             for cells, tol in zip(p["levels"][phi], p["tols"], strict=True)])
    for phi, cells, tol, t_end in plan:
        sim, r = drag_run(case, comm, phi, cells, overrides, t_end)
        r["tolerance"] = tol
        r["passed"] = bool(r["error"] <= tol)
        runs.append(r)
    worst = max(r["error"] / r["tolerance"] for r in runs)
    params = {"Re": p["U"], "Ma": p["ma"], "resolution": "a/dx ~ 5, 7.5, 10" if not quick else "a/dx ~ 5",
              "t_end": f"{p['t_end']} L^2/nu",
              "reference": "Zick & Homsy (1982) / Sangani & Acrivos (1982) K(phi), physics.md 8.4"}
    return case_result(case, "max |K / K_ZH - 1| scaled to the a/dx ~ 5 tolerance (4%; 2% finer)",
                       worst * p["tols"][0], p["tols"][0], sim, t0, params, {"runs": runs})


# tol_quick: the quick form (phi = 0.125, 16 cells: a/dx = 4.96) is, in the sphere's frame, the fixed
# array of periodic-array-drag's a/dx ~ 5 level at the same phi and cells (`_settling`), whose K carries
# that level's tolerance DRAG["tols"][0] = 4% (issue 11; K there -3.0% after the same 0.3 L^2/nu, -2.64%
# after the full 0.45: tests/validation/test_quick.py, docs/validation.md)
SETTLING = dict(phi=0.064, cells=20, quick_cells=16, quick_phi=0.125, U=0.05, ma=0.01, t_end=0.45,
                t_end_quick=0.3, tol=0.02, tol_quick=DRAG["tols"][0])


def _settling(case, comm, quick, overrides):
    """Free sphere under a constant force in a periodic box (the fluid carries the opposite force, so the
    total momentum stays zero). Its terminal velocity relative to the mean fluid velocity must be
    F / (6 pi eta a K(phi) (1 - phi)^2): in the sphere's frame this is the fixed array driven by the fluid
    force density G = F / V_fluid, whose superficial velocity G L^3 / (6 pi eta a K) is (1 - phi) times
    the velocity difference (K as in drag_run; physics.md 8.4)."""
    p = SETTLING
    phi, cells = (p["quick_phi"], p["quick_cells"]) if quick else (p["phi"], p["cells"])
    t_end = p["t_end_quick"] if quick else p["t_end"]
    scene = load_scene(array_scene(phi, cells, case, "free", p["U"], p["ma"], t_end), overrides)
    t0 = time.perf_counter()
    sim = Simulation(scene, comm)
    # the scene's fluid force assumed the continuum fluid volume; make the total external force exactly
    # zero for the lattice's actual fluid mass, so the total momentum is conserved (checked below)
    _, n_fluid = _fluid_mean_velocity(sim)
    sim.body_force[0] = -scene.spheres[0].force[0] / (n_fluid * sim.mass)
    sim.initialise()
    L = scene.domain.size[0]
    hist = []
    for frac in (0.8, 0.9, 1.0):
        advance_guarded(sim, frac * scene.time.t_end)
        s, n = _fluid_mean_velocity(sim)
        hist.append(sim.spheres.velocity[0, 0] - s[0] / n)
    phi_actual = 4 * math.pi / 3 / L**3
    K = analytic.cubic_array_drag(phi_actual)
    F = scene.spheres[0].force[0]
    v_ref = F / (6 * math.pi * K * (1 - phi_actual) ** 2)
    err = abs(hist[-1] / v_ref - 1)
    params = {"phi": phi_actual, "L/dx": cells, "resolution": f"a/dx = {1.0 / sim.dx:.3g}", "Re": p["U"],
              "Ma": p["ma"], "t_end": f"{t_end} L^2/nu",
              "reference": "Hasimoto / Zick & Homsy periodic-array drag, physics.md 8.4"}
    # total momentum of fluid and sphere: the external forces cancel, so it stays zero
    s, n = _fluid_mean_velocity(sim)
    momentum = sim.mass * s[0] + sim.spheres.mass[0] * sim.spheres.velocity[0, 0]
    extra = {"v_rel": float(hist[-1]), "v_ref": float(v_ref),
             "v_drift_last_20pct": abs(hist[-1] / hist[0] - 1),
             "momentum_x_over_sphere_momentum":
                 float(momentum / (sim.spheres.mass[0] * sim.spheres.velocity[0, 0]))}
    return case_result(case, "|V_rel / V_ref - 1|", err, p["tol_quick"] if quick else p["tol"], sim, t0,
                       params, extra)


SPHERE_CASES = {
    "sphere-rotation-newtonian": bind_case("sphere-rotation-newtonian", _rotation),
    "periodic-array-drag": bind_case("periodic-array-drag", _array_drag),
    "sphere-settling": bind_case("sphere-settling", _settling),
}
