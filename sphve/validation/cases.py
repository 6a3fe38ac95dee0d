"""Validation cases of `sphve validate`: SPH runs compared with analytic solutions (physics.md 8).

Every case reports the largest error over its sample times, as a fraction of a reference scale, and
the parameters it ran with. Errors are max-norms over all fluid particles (or over the channel core
for conformation) on all ranks.
"""

import time

import numpy as np

from ..scene import load_scene
from ..simulation import Simulation
from . import analytic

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


def _advance_to(sim, t):
    """Step until the simulation time reaches t (to within round-off)."""
    while sim.t < t - 1e-9 * sim.dt:
        sim.step()


def _global_max(sim, local):
    return sim.decomp.max(float(local) if np.size(local) else 0.0)


def _velocity_error(sim, u_exact, scale):
    """max over fluid particles of |u_x - u_exact(z)| / scale (all ranks)."""
    m = sim.fluid_mask()
    z = sim.p["x"][m, 2]
    u = sim.p["v"][m, 0]
    local = np.max(np.abs(u - u_exact(z))) / scale if m.any() else 0.0
    return _global_max(sim, local)


def _result(case, quantity, errors, tol, sim, t0, params):
    err = max(errors.values())
    return {
        "case": case,
        "quantity": quantity,
        "error": err,
        "tolerance": tol,
        "passed": bool(err <= tol),
        "wall_s": round(time.perf_counter() - t0, 3),
        "n_particles": sim.n_total(),
        "ranks": sim.decomp.size,
        "steps": sim.step_count,
        "dt": sim.dt,
        "dt_limit": sim.timestep.binding,
        "errors_at_times": {f"{t:g}": e for t, e in errors.items()},
        "parameters": params,
    }


def _startup_case(case, comm, quick, log, kind):
    """Start-up Couette (walls at -V, +V) or body-force Poiseuille of Oldroyd-B vs Waters & King series."""
    p = STARTUP[case]
    nz = p["nz"]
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
    scene = load_scene(_channel_scene(case, nz, fluid, walls, max(times)))
    t0 = time.perf_counter()
    sim = Simulation(scene, comm)
    sim.evaluate_rates()
    errors = {}
    for t in times:
        _advance_to(sim, t)
        errors[t] = _velocity_error(sim, lambda z, t=sim.t: exact(z, t), scale)
    E = lam * eta / (rho * 1.0**2)
    params = {"beta": beta, "beta_s": 1 - beta, "E": E, "lambda": lam,
              "Re": rho * scale * 1.0 / eta, "Ma": scale / c_s, "resolution": f"L/dx = {nz}", "c_s": c_s,
              "reference": "Waters & King (1970) series, physics.md 8.1/8.2"}
    if kind == "couette":
        params["Wi"] = lam * 2 * p["V"]
    return _result(case, "max |u - u_exact| / " + ("V" if kind == "couette" else "U0"),
                   errors, p["tol"], sim, t0, params)


STARTUP = {
    "couette-startup": dict(nz=40, eta=1.0, beta=0.7, lam=0.5, c_s=10.0, V=1.0, tol=0.02,
                            times=[0.1, 0.2, 0.3, 0.5, 1.0], quick_times=[0.1, 0.2, 0.3]),
    "poiseuille-startup": dict(nz=40, eta=1.0, beta=0.9, lam=0.5, c_s=20.0, U0=1.0, tol=0.02,
                               times=[0.1, 0.2, 0.3, 0.5, 1.0], quick_times=[0.1, 0.2, 0.3]),
    "poiseuille-newtonian": dict(nz=20, eta=1.0, beta=0.0, lam=0.0, c_s=20.0, U0=1.0, tol=0.01,
                                 times=[0.02, 0.05, 0.1, 0.2, 0.5], quick_times=[0.02, 0.05]),
}


def _couette_steady(case, comm, quick, log):
    """Steady Couette of Oldroyd-B: core conformation vs c_xx = 1 + 2 Wi^2, c_xz = Wi (physics.md 8.3)."""
    nz, V, lam, beta, eta, c_s = 40, 1.0, 0.25, 0.5, 1.0, 10.0
    gamma = 2 * V / 1.0
    Wi = lam * gamma
    t_end = 1.0 if quick else 3.0
    fluid = {"rho": 1.0, "eta": eta, "beta": beta, "relaxation_time": lam, "c_s": c_s}
    walls = {"normal": "z", "velocity_low": [-V, 0, 0], "velocity_high": [V, 0, 0]}
    scene = load_scene(_channel_scene(case, nz, fluid, walls, t_end))
    t0 = time.perf_counter()
    sim = Simulation(scene, comm)
    sim.evaluate_rates()
    _advance_to(sim, t_end)
    m = sim.fluid_mask() & (np.abs(sim.p["x"][:, 2] - 0.5) < 0.25)
    c = sim.p["c"][m]
    cxx, cxz = 1 + 2 * Wi**2, Wi
    local = max(np.max(np.abs(c[:, 0] - cxx)) / cxx, np.max(np.abs(c[:, 2] - cxz)) / cxz) if m.any() else 0.0
    err = _global_max(sim, local)
    params = {"beta": beta, "Wi": Wi, "lambda": lam, "gamma_dot": gamma, "Re": V / eta, "Ma": V / c_s,
              "resolution": f"L/dx = {nz}", "t_end": t_end, "core": "|z - L/2| < L/4",
              "reference": "homogeneous shear steady state, physics.md 8.3"}
    return _result(case, "max rel. error of c_xx and c_xz in the core", {t_end: err},
                   0.01, sim, t0, params)


CASES = {
    "couette-startup": lambda comm, quick, log: _startup_case("couette-startup", comm, quick, log, "couette"),
    "poiseuille-startup": lambda comm, quick, log: _startup_case("poiseuille-startup", comm, quick, log, "pois"),
    "couette-steady": lambda comm, quick, log: _couette_steady("couette-steady", comm, quick, log),
    "poiseuille-newtonian": lambda comm, quick, log: _startup_case("poiseuille-newtonian", comm, quick, log,
                                                                   "pois"),
}


def run_case(name, comm, quick=False, log=True):
    """Run one validation case on `comm`; returns its result dict (same on every rank)."""
    return CASES[name](comm, quick, log)
