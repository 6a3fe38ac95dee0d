"""The result record every validation case returns (the keys `sphve validate --json` promises)."""

import time


def advance_to(sim, t):
    """Step until the simulation time reaches t (to within round-off)."""
    while sim.t < t - 1e-9 * sim.dt:
        sim.step()


def case_result(case, quantity, error, tol, sim, t0, params, extra=None):
    """One case's JSON-ready result: error and tolerance as fractions, pass flag, cost and parameters."""
    res = {
        "case": case,
        "quantity": quantity,
        "error": float(error),
        "tolerance": tol,
        "passed": bool(tol is None or error <= tol),  # tol None: a report-only case
        "wall_s": round(time.perf_counter() - t0, 3),
        "n_particles": sim.n_total(),
        "n_of_kinds": sim.n_of_kinds(),
        "polymer": bool(sim.scene.fluid.polymer),
        "ranks": sim.decomp.size,
        "steps": sim.step_count,
        "dt": sim.dt,
        "dt_limit": sim.timestep.binding,
    }
    res.update(extra or {})
    res["parameters"] = params
    return res


def bind_case(name, func):
    """The `CASES` entry (comm, quick, overrides -> result) of a case func(name, comm, quick, overrides)."""
    return lambda comm, quick, overrides: func(name, comm, quick, overrides)
