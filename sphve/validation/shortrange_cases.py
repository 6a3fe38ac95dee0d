"""Validation cases of the short-range sphere interactions (issue 13): lubrication with the SPH far field,
repulsion, closed boxes, and stiff cases. Lengths in units of the sphere radius a = 1; rho = 1.
"""

import math
import time

import numpy as np

from ..scene import load_scene
from ..simulation import Simulation
from . import analytic
from .report import case_result

GAPS = (1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01)  # gaps s/a at which the approach velocity is compared


def _fluid(eta, c_s):
    return {"eta": eta, "c_s": c_s}


def squeeze_scene(res=5, box=10, s0=1.2, U=0.05, ma=0.05, eta=1.0, wall=False, force_factor=1.0, extra=None):
    """Two equal spheres (or, with ``wall``, one sphere above the floor of a z-channel) driven towards each
    other by constant forces of the size that moves an isolated sphere at U (Re = U a/nu), starting at gap
    s0; a periodic box of side ``box`` (a z-channel of that height with ``wall``)."""
    L = float(box)
    F = 6 * math.pi * eta * U * force_factor
    d = {"name": "squeeze-wall" if wall else "squeeze-pair",
         "domain": {"size": [L, L, L], "dx": 1.0 / res},
         "fluid": _fluid(eta, U / ma), "time": {"t_end": 1e9}}
    if wall:
        d["walls"] = {"normal": "z"}
        d["lubrication"] = {"walls": True}
        d["spheres"] = [{"centre": [L / 2, L / 2, 1.0 + s0], "radius": 1.0, "force": [0.0, 0.0, -F]}]
    else:
        half = 1.0 + 0.5 * s0
        d["spheres"] = [{"centre": [L / 2 - half, L / 2, L / 2], "radius": 1.0, "force": [F, 0.0, 0.0]},
                        {"centre": [L / 2 + half, L / 2, L / 2], "radius": 1.0, "force": [-F, 0.0, 0.0]}]
    if extra:
        for table, values in extra.items():
            d.setdefault(table, {}).update(values)
    return d, F


def _gap_and_speed(sim, wall):
    """Current gap s and approach speed (relative velocity along the line of centres, per sphere for the
    pair: U = -(V1 - V2).e/2; for the wall: -V_z)."""
    s = sim.spheres
    if wall:
        return s.centre[0, 2] - 1.0, -s.velocity[0, 2]
    dx = s.centre[1] - s.centre[0]
    r = np.linalg.norm(dx)
    e = dx / r
    return r - 2.0, 0.5 * float(np.dot(s.velocity[0] - s.velocity[1], e))


def squeeze_run(case, comm, res, box, gaps, overrides=(), wall=False, t_factor=3.0, dt=None, s0=1.2):
    """Run a squeeze until the smallest gap of ``gaps`` is passed; returns (sim, samples (t, s, U), F)."""
    d, F = squeeze_scene(res, box, s0=s0, wall=wall)
    if dt is not None:
        d["time"]["dt"] = dt
    scene = load_scene(d, overrides)
    sim = Simulation(scene, comm)
    sim.initialise()
    eta = scene.fluid.eta
    samples = []
    target = min(gaps)
    # time budget: t_factor times the time the exact resistance needs to close from s0 to the last gap
    t_max = t_factor * _closing_time(F, eta, s0, target, wall)
    while True:
        sim.step()
        s, u = _gap_and_speed(sim, wall)
        samples.append((sim.t, s, u))
        if s <= 0.9 * target or sim.t > t_max:
            break
    return sim, np.array(samples), F


def _closing_time(F, eta, s0, s1, wall, n=400):
    """Time for the exact resistance law to take the gap from s0 to s1 (quasi-steady Stokes)."""
    s = np.geomspace(s1, s0, n)
    if wall:
        lam = np.array([analytic.squeeze_wall_factor(1.0 + x) for x in s])
        u = F / (6 * math.pi * eta * lam)
    else:
        lam = np.array([analytic.squeeze_pair_factor(1.0 + 0.5 * x) for x in s])
        u = 2 * F / (6 * math.pi * eta * lam)  # the gap closes at twice each sphere's speed
    return float(np.trapezoid(1.0 / u, s))


def squeeze_errors(samples, F, eta, gaps, wall):
    """Approach speed at each gap (interpolated in log s) against the exact resistance."""
    s, u = samples[:, 1], samples[:, 2]
    order = np.argsort(s)
    rows = []
    for g in gaps:
        if g < s.min() or g > s.max():
            rows.append({"gap": g, "U": None, "U_ref": None, "error": None})
            continue
        u_g = float(np.interp(np.log(g), np.log(s[order]), u[order]))
        lam = analytic.squeeze_wall_factor(1.0 + g) if wall else analytic.squeeze_pair_factor(1.0 + 0.5 * g)
        u_ref = F / (6 * math.pi * eta * lam)
        rows.append({"gap": g, "U": u_g, "U_ref": u_ref, "error": u_g / u_ref - 1})
    return rows


SQUEEZE = dict(res=5, box=10, res_quick=4, box_quick=8, gaps_quick=(1.0, 0.5, 0.2, 0.1), tol=0.10)


def _squeeze(case, comm, quick, overrides, wall=False):
    """Two spheres (or a sphere and a wall) squeezed by constant forces: approach speed against the exact
    Stokes resistance (physics.md 8.5) at gaps 1a ... 0.01a (SPH far field and lubrication together)."""
    p = SQUEEZE
    res, box = (p["res_quick"], p["box_quick"]) if quick else (p["res"], p["box"])
    gaps = p["gaps_quick"] if quick else GAPS
    t0 = time.perf_counter()
    sim, samples, F = squeeze_run(case, comm, res, box, gaps, overrides, wall=wall)
    eta = sim.scene.fluid.eta
    rows = squeeze_errors(samples, F, eta, gaps, wall)
    missing = [r["gap"] for r in rows if r["error"] is None]
    err = max((abs(r["error"]) for r in rows if r["error"] is not None), default=math.inf)
    if missing:
        err = math.inf
    ref = "Brenner (1961) sphere-wall series" if wall else "two-sphere free-surface series"
    params = {"Re": 0.05, "Ma": 0.05, "resolution": f"a/dx = {res}", "box": f"{box}a",
              "lubrication cut-off": f"{sim.scene.lubrication.cutoff} dx",
              "reference": f"{ref}, physics.md 8.5"}
    extra = {"gaps": rows, "min_gap": float(samples[:, 1].min()), "missing_gaps": missing,
             "sweeps_last": next((t.sweeps for t in sim.terms if hasattr(t, "sweeps")), None)}
    return case_result(case, "max |U/U_exact - 1| over the gaps", err, p["tol"], sim, t0, params, extra)


def _case(name, func, **kw):
    return lambda comm, quick, overrides: func(name, comm, quick, overrides, **kw)


SHORTRANGE_CASES = {
    "squeeze-pair": _case("squeeze-pair", _squeeze),
    "squeeze-wall": _case("squeeze-wall", _squeeze, wall=True),
}
