"""`sphve stability`: a matrix of short runs on stiff and extreme parameters, each `stable` or stopped with
the exact reason (a guard, or the scene refused at load).

A run is stable when it completes its steps with every guard quiet (`guards`): all values finite, every
conformation tensor positive definite, the density error below guards.density_error, max|v|/c_s below
guards.mach (which bounds the kinetic energy by M (0.5 c_s)^2 / 2), no fluid beyond a wall, no sphere
overlap, and a fixed dt within the acceleration limit (an automatic dt adapts). The cells follow
docs/stability.md; ``quick`` is the subset the test suite runs.
"""

import math
import time

import numpy as np

from ..core.simulation import Simulation
from ..core.state import FLUID
from ..core.timestep import TimeStepError
from ..physics.diagnostics import kinetic_energy, max_density_error, min_conformation_eigenvalue
from ..run import smoke
from ..run.control import RunControl
from ..run.guards import GuardViolation
from ..run.loop import advance, guard_actions
from ..scene import SceneError, load_scene, scene_data


def _couette(wi, beta, res=10):
    """Oldroyd-B Couette between walls at -V and +V (couette-startup at L/dx = ``res``): Wi = lambda
    gamma_dot with gamma_dot = 2V/L."""
    d = scene_data("couette-startup")
    L = d["domain"]["size"][2]
    v = d["walls"]["velocity_high"][0]
    gamma = 2 * v / L
    d["domain"]["dx"] = L / res
    d["time"]["t_end"] = 6.0 * L / (2 * v)  # a strain gamma_dot t of 6
    d["fluid"]["beta"] = beta
    d["fluid"]["relaxation_time"] = wi / gamma
    d["name"] = f"couette Wi={wi:g} beta={beta:g}"
    return d


def _sphere_shear(de, beta=0.9):
    """The rotation benchmark's sphere in Oldroyd-B shear (sphere-in-shear, gamma_dot = 1) at a/dx = 2.5:
    De = lambda gamma_dot."""
    d = scene_data("sphere-in-shear")
    d["domain"]["dx"] = 0.4
    d["fluid"]["beta"] = beta
    d["fluid"]["relaxation_time"] = de
    d["name"] = f"sphere in shear De={de:g} beta={beta:g}"
    return d


def _stiff(kind):
    from .shortrange_cases import stiff_scene

    d, _ = stiff_scene(kind)
    return d


def _scaled(key, factor, scene="couette-startup"):
    d = scene_data(scene)
    table, name = key.split(".")
    value = d[table][name]
    d[table][name] = [factor * v for v in value] if isinstance(value, list) else factor * value
    d["name"] = f"{scene} {key} x{factor:g}"
    return d


def _fixed_dt(factor):
    """couette-startup with a fixed dt of ``factor`` times the automatic limit (forced above it): the limit
    a run takes, with the wall speed in the sound limit, before the initial-acceleration check."""
    from ..core.timestep import scene_timestep

    d = scene_data("couette-startup")
    limit = min(scene_timestep(load_scene(d)).limits.values())  # the run's own (plan = run)
    d["time"]["dt"] = factor * limit
    d["time"]["force_dt"] = factor > 1
    d["name"] = f"couette-startup fixed dt = {factor:g} x automatic"
    return d


def cells(quick=False):
    """The matrix: (group, label, scene dict, steps)."""
    out = []
    wis = (0.01, 100.0) if quick else (0.01, 1.0, 10.0, 100.0)
    betas = (0.1, 0.99) if quick else (0.1, 0.5, 0.9, 0.99)
    steps = 50 if quick else 200
    for wi in wis:  # to a strain of 6 (t_end), long enough for c to grow at high Wi (c_xx ~ (gamma t)^2)
        for beta in betas:
            out.append(("oldroyd-b couette", f"Wi = {wi:g}, beta = {beta:g}", _couette(wi, beta),
                        steps if quick else 20000))
    for de in (() if quick else (2.0, 5.0)):
        out.append(("sphere in shear", f"De = {de:g}, beta = 0.9", _sphere_shear(de), steps))
    for kind, label in (("close", "lubrication from s = 2 s_min"),
                        ("repulsion", "repulsion F_rep = 100, tau = 1000")):
        if not quick or kind == "repulsion":
            out.append(("short range", label, _stiff(kind), 60 if quick else 200))
    out.append(("solvent", "viscosity x100 (automatic dt)", _scaled("fluid.eta", 100.0), steps))
    out.append(("solvent", "sound speed x10 (automatic dt)", _scaled("fluid.c_s", 10.0), steps))
    for f in ((2.0,) if quick else (0.5, 1.0, 2.0)):
        out.append(("time step", f"fixed dt {f:g} x the automatic limit", _fixed_dt(f), steps))
    out.append(("time step", "fixed dt 10 x the limit (forced)", _fixed_dt(10.0), steps))
    out.append(("driving", "Poiseuille body force x10^4",
                _scaled("fluid.body_force", 1e4, "poiseuille-startup"), steps))
    return out


def run_cell(group, label, data, steps, comm):
    """Run one cell for ``steps`` steps under the guards; returns its row (outcome "stable", "stopped" or
    "refused", with the reason)."""
    row = {"group": group, "cell": label, "steps_asked": steps}  # or to the scene's t_end, if sooner
    t0 = time.perf_counter()
    try:
        scene = load_scene(data)
        sim = Simulation(scene, comm)
        sim.initialise()
    except (SceneError, TimeStepError) as exc:
        row.update(outcome="refused", reason=str(exc), steps=0, wall_s=time.perf_counter() - t0)
        return row
    control = RunControl(scene.time.t_end, steps)
    actions = guard_actions(sim, control, guards=True)  # the matrix judges the guards, whatever the scene
    dt0 = sim.dt
    try:
        advance(sim, control, actions)
        row.update(outcome="smoke" if smoke.active() else "stable", reason="")
    except GuardViolation as exc:
        row.update(outcome="stopped", reason=str(exc), guard=exc.guard)
    p = sim.p
    fluid = p["kind"] == FLUID
    finite = np.isfinite(p["v"]).all()
    row.update(
        steps=sim.step_count, t=sim.t, dt0=dt0, dt=sim.dt, dt_changes=actions[0].changes,
        binding=sim.timestep.binding, wall_s=time.perf_counter() - t0,
        kinetic_energy=float(sim.decomp.sum(np.array([kinetic_energy(p["v"], sim.mass, fluid)]))[0])
        if finite else math.inf,
        max_density_error=sim.decomp.max(float(max_density_error(p["d"], sim.mass, scene.fluid.rho, fluid))),
        min_eig_c=(sim.decomp.min(float(min_conformation_eigenvalue(p["c"], fluid))) if sim.polymer
                   else None),
        n_particles=sim.n_total(), ranks=sim.decomp.size)
    return row


def run_matrix(comm, quick=False, report=None):
    """Every cell in turn; ``report(row)`` is called after each (rank 0 prints)."""
    rows = []
    for group, label, data, steps in cells(quick):
        row = run_cell(group, label, data, steps, comm)
        rows.append(row)
        if report:
            report(row)
    return rows
