"""Validation cases of `sphve validate`: SPH runs compared with analytic solutions (physics.md 8).

Every case reports the largest error over its sample times, as a fraction of a reference scale, and
the parameters it ran with. Errors are max-norms over all fluid particles (or over the channel core
for conformation) on all ranks.
"""

import math
import time

import numpy as np

from ..core.simulation import Simulation
from ..run import smoke
from ..run.guards import GuardViolation
from ..run.loop import advance_guarded
from ..scene import load_scene
from . import analytic
from .report import case_result
from .shear_cases import SHEAR_CASES
from .shortrange_cases import SHORTRANGE_CASES
from .sphere_cases import SPHERE_CASES
from .suspension_cases import SUSPENSION_CASES

# Channel of width L = 1 between walls normal to z; x and y periodic (8 dx wide: 2 cut-offs).


def _channel_scene(name, nz, fluid, walls, t_end, width_cells=8):
    """Scene dict of a z-channel of width 1 resolved by nz particles, periodic over width_cells in x, y."""
    dx = 1.0 / nz
    w = width_cells * dx
    return {
        "name": name,
        "domain": {"size": [w, w, 1.0], "dx": dx},
        "fluid": fluid,
        "walls": walls,
        "time": {"t_end": t_end},
    }


def _global_max(sim, local):
    return sim.decomp.max(float(local) if np.size(local) else 0.0)


def _velocity_error(sim, u_exact, scale):
    """max over fluid particles of |u_x - u_exact(z)| / scale (all ranks)."""
    m = sim.fluid_mask()
    z = sim.p["x"][m, 2]
    u = sim.p["v"][m, 0]
    local = np.max(np.abs(u - u_exact(z))) / scale if m.any() else 0.0
    return _global_max(sim, local)


def _result(case, quantity, errors, tol, sim, t0, params, checks=True):
    """The largest error over the sample times, with each time's error listed."""
    return case_result(case, quantity, max(errors.values()), tol, sim, t0, params,
                       {"errors_at_times": {f"{t:g}": e for t, e in errors.items()}}, checks)


def _startup_case(case, comm, quick, overrides, kind, nz=None):
    """Start-up Couette (walls at -V, +V) or body-force Poiseuille of Oldroyd-B vs Waters & King series."""
    p = STARTUP[case]
    nz = nz or p["nz"]
    rho, eta, beta, lam, c_s = 1.0, p["eta"], p["beta"], p["lam"], p["c_s"]
    eta_s, eta_p = (1 - beta) * eta, beta * eta
    times = p["quick_times"] if quick else p["times"]
    fluid = {"rho": rho, "eta": eta, "beta": beta, "relaxation_time": lam, "c_s": c_s}
    if kind == "couette":
        V = p["V"]
        walls = {"normal": "z", "velocity_low": [-V, 0, 0], "velocity_high": [V, 0, 0]}
        scale = V

        def exact(z, t):
            return analytic.couette_startup_symmetric(z, t, 1.0, rho, eta_s, eta_p, lam, V)
    else:
        U0 = p["U0"]
        g = 8.0 * eta * U0 / rho  # U0 = rho g L^2/(8 eta_0)
        fluid["body_force"] = [g, 0.0, 0.0]
        walls = {"normal": "z"}
        scale = U0

        def exact(z, t):
            return analytic.poiseuille_startup(z, t, 1.0, rho, eta_s, eta_p, lam, g)
    scene = load_scene(_channel_scene(case, nz, fluid, walls, max(times)), overrides)
    t0 = time.perf_counter()
    sim = Simulation(scene, comm)
    sim.initialise()
    errors = {}
    for t in times:
        advance_guarded(sim, t)
        errors[t] = _velocity_error(sim, lambda z, t=sim.t: exact(z, t), scale)
    E = lam * eta / (rho * 1.0**2)
    params = {"beta": beta, "beta_s": 1 - beta, "E": E, "lambda": lam,
              "Re": rho * scale * 1.0 / eta, "Ma": scale / c_s, "resolution": f"L/dx = {nz}", "c_s": c_s,
              "reference": "Waters & King (1970) series, physics.md 8.1/8.2"}
    if kind == "couette":
        params["Wi"] = lam * 2 * p["V"]
    return _result(case, "max |u - u_exact| / " + ("V" if kind == "couette" else "U0"),
                   errors, p["tol_quick"] if quick else p["tol"], sim, t0, params)


# tolerances of the default model at L/dx = 40 (issue 11); model = "paper" slips at its walls (README).
# tol_quick = tol: the quick form is the same channel at the same L/dx = 40, sampled at the full form's
# first times only, so the bound of that resolution holds for it (tests/validation/test_quick.py).
STARTUP = {
    "couette-startup": dict(nz=40, eta=1.0, beta=0.7, lam=0.5, c_s=10.0, V=1.0, tol=0.01, tol_quick=0.01,
                            times=[0.1, 0.2, 0.3, 0.5, 1.0], quick_times=[0.1, 0.2, 0.3]),
    "poiseuille-startup": dict(nz=40, eta=1.0, beta=0.9, lam=0.5, c_s=20.0, U0=1.0, tol=0.02,
                               tol_quick=0.02, times=[0.1, 0.2, 0.4, 0.6, 1.0], quick_times=[0.1, 0.2]),
    "poiseuille-newtonian": dict(nz=40, eta=1.0, beta=0.0, lam=0.0, c_s=20.0, U0=1.0, tol=0.01,
                                 tol_quick=0.01, times=[0.02, 0.05, 0.1, 0.2, 0.5], quick_times=[0.02, 0.05]),
}


def _core_shear_rate(sim, core):
    """Least-squares slope du_x/dz of the fluid particles in the core (all ranks)."""
    m = sim.fluid_mask() & core
    z, u = sim.p["x"][m, 2], sim.p["v"][m, 0]
    sums = sim.decomp.sum(np.array([m.sum(), z.sum(), u.sum(), (z * z).sum(), (z * u).sum()], dtype=float))
    n, sz, su, szz, szu = sums
    return (n * szu - sz * su) / (n * szz - sz * sz)


def _conformation_error(sim, core, cxx, cxz):
    m = sim.fluid_mask() & core
    c = sim.p["c"][m]
    local = max(np.max(np.abs(c[:, 0] - cxx)) / cxx, np.max(np.abs(c[:, 2] - cxz)) / cxz) if m.any() else 0.0
    return _global_max(sim, local)


def _couette_steady(case, comm, quick, overrides):
    """Couette of Oldroyd-B started from the steady linear velocity profile with c = I.

    Full case: run 10 lambda to steady state and compare the core conformation with c_xx = 1 + 2 Wi^2,
    c_xz = Wi at the imposed Wi = lambda 2V/L (physics.md 8.3). Quick case: at t = 2 and 3 lambda,
    compare with the homogeneous start-up solution at the core shear rate measured from the particles
    (2 lambda and 3 lambda: by then the memory of the short velocity transient has decayed)
    (a check of Eq. 5-6 and the velocity-gradient estimate, independent of the wall slip).
    """
    p = STEADY
    nz = p["nz_quick"] if quick else p["nz"]
    V, lam, beta, eta, c_s = p["V"], p["lam"], p["beta"], p["eta"], p["c_s"]
    gamma = 2 * V / 1.0
    Wi = lam * gamma
    t_end = 3 * lam if quick else 10 * lam
    fluid = {"rho": 1.0, "eta": eta, "beta": beta, "relaxation_time": lam, "c_s": c_s}
    walls = {"normal": "z", "velocity_low": [-V, 0, 0], "velocity_high": [V, 0, 0]}
    scene = load_scene(_channel_scene(case, nz, fluid, walls, t_end), overrides)
    t0 = time.perf_counter()
    sim = Simulation(scene, comm)
    fl = sim.fluid_mask()
    sim.p["v"][fl, 0] = V * (2 * sim.p["x"][fl, 2] - 1.0)
    sim.initialise()
    errors = {}
    params = {"beta": beta, "Wi": Wi, "lambda": lam, "gamma_dot": gamma, "Re": V / eta, "Ma": V / c_s,
              "resolution": f"L/dx = {nz}", "t_end": t_end, "core": "|z - L/2| < L/4",
              "initial": "u = V (2z/L - 1), c = I"}

    def core():
        return np.abs(sim.p["x"][:, 2] - 0.5) < 0.25

    if quick:
        for t in (2 * lam, 3 * lam):  # the velocity transient (viscous time ~0.1) has faded from c
            advance_guarded(sim, t)
            g = _core_shear_rate(sim, core())
            ref = analytic.homogeneous_shear_conformation(sim.t, lam, g)
            errors[t] = _conformation_error(sim, core(), ref["c_xx"], ref["c_xy"])
        params["reference"] = "homogeneous shear start-up at the measured core shear rate, physics.md 8.3"
        params["core_shear_rate"] = g
        quantity = "max rel. error of c_xx and c_xz in the core (start-up, measured shear rate)"
    else:
        advance_guarded(sim, t_end)
        errors[t_end] = _conformation_error(sim, core(), 1 + 2 * Wi**2, Wi)
        g = _core_shear_rate(sim, core())
        Wl = lam * g
        params["core_shear_rate"] = g
        params["error_at_core_Wi"] = _conformation_error(sim, core(), 1 + 2 * Wl**2, Wl)
        params["reference"] = "steady homogeneous shear at the imposed Wi = 2 V lambda / L, physics.md 8.3"
        quantity = "max rel. error of c_xx and c_xz in the core"
    checks = True
    if not quick:  # no wall slip: the core shears at the imposed rate
        rate_error = abs(g / gamma - 1)
        checks = rate_error <= p["shear_rate_tol"]
    res = _result(case, quantity, errors, p["tol_quick"] if quick else p["tol"], sim, t0, params, checks)
    if not quick:
        res["core_shear_rate_error"] = rate_error
    return res


# tol_quick: the quick form's own reference (the start-up at the measured core rate, which no wall slip
# enters) at L/dx = 20, a third of the full resolution: 1% relative on c, the bound the case held at
# every resolution before issue 11 tightened the L/dx = 60 form to 0.5% (tests/validation/test_quick.py)
STEADY = dict(nz=60, nz_quick=20, V=1.0, lam=0.25, beta=0.8, eta=1.0, c_s=10.0, tol=0.005, tol_quick=0.01,
              shear_rate_tol=0.002)


def _resolution_study(case, comm, quick, overrides):
    """Report only: poiseuille-newtonian at L/dx = 20, 40 and 80 (10 and 20 in the quick form), to show
    whether the error of the default model converges or is a cancellation at one resolution (issue 11)."""
    levels = (10, 20) if quick else (20, 40, 80)
    t0 = time.perf_counter()
    rows = []
    for nz in levels:
        res = _startup_case("poiseuille-newtonian", comm, quick, overrides, "pois", nz=nz)
        rows.append({"L/dx": nz, "error": res["error"], "errors_at_times": res["errors_at_times"],
                     "n_particles": res["n_particles"], "steps": res["steps"], "wall_s": res["wall_s"]})
    params = dict(res["parameters"], resolution="L/dx = " + ", ".join(map(str, levels)))
    # the finest level's run stands for the case's particles, steps and dt (`report.run_fields`)
    return case_result(case, "max |u - u_exact| / U0 at each L/dx (report only)", rows[-1]["error"], None,
                       res, t0, params, {"levels": rows, "report_only": True})


def _case(name, func, *extra):
    return lambda comm, quick, overrides: func(name, comm, quick, overrides, *extra)


CASES = {
    "couette-startup": _case("couette-startup", _startup_case, "couette"),
    "poiseuille-startup": _case("poiseuille-startup", _startup_case, "pois"),
    "couette-steady": _case("couette-steady", _couette_steady),
    "poiseuille-newtonian": _case("poiseuille-newtonian", _startup_case, "pois"),
    "poiseuille-newtonian-resolution": _case("poiseuille-newtonian-resolution", _resolution_study),
    **SPHERE_CASES,
    **SHORTRANGE_CASES,
    **SHEAR_CASES,
    **SUSPENSION_CASES,
}


def run_case(name, comm, quick=False, overrides=()):
    """Run one validation case on `comm`; returns its result dict (same on every rank).

    `overrides` ("key=value" scene overrides, e.g. walls.ratio_cap=1e9) are applied to the case's
    scene for sensitivity studies and recorded in the result.
    """
    t0 = time.perf_counter()
    try:
        res = CASES[name](comm, quick, tuple(overrides))
    except smoke.SmokeStop as exc:  # the shortened form (SPHVE_SMOKE): the case ran, it judges nothing
        res = smoke.result(exc, t0, case=name, quantity="smoke run (SPHVE_SMOKE)", tolerance=None,
                           parameters={})
    except GuardViolation as exc:  # the guards of `sphve run` stopped the case: it fails, saying why
        res = {"case": name, "quantity": f"stopped by the {exc.guard!r} guard", "error": math.inf,
               "tolerance": None, "passed": False, "result": "FAIL", "guard": exc.guard, "reason": str(exc),
               "wall_s": round(time.perf_counter() - t0, 3), **getattr(exc, "summary", {}), "parameters": {}}
    if overrides:
        res["overrides"] = list(overrides)
    return res
