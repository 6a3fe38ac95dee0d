"""The result record every validation case returns (the keys `sphve validate --json` promises)."""

import time
from collections.abc import Mapping

#: ``tol`` of a quick form that has no justified bound of its own: its result is a smoke run ("result":
#: "smoke", ``passed`` None, ``smoke_reason`` SMOKE_REASON): it ran and its numbers are reported, but
#: nothing judges them
SMOKE = "smoke"
SMOKE_REASON = "no bound for the quick form"

#: What a result states of the simulation it ran (a case of several runs: its last), and how a
#: `Simulation` gives it. A composite case passes a finished case's result dict in its place.
_RUN_FIELDS = {
    "n_particles": lambda sim: sim.n_total(),
    "n_of_kinds": lambda sim: sim.n_of_kinds(),
    "polymer": lambda sim: bool(sim.scene.fluid.polymer),
    "ranks": lambda sim: sim.decomp.size,
    "steps": lambda sim: sim.step_count,
    "dt": lambda sim: sim.dt,
    "dt_start": lambda sim: sim.timestep.dt,
    "dt_limit": lambda sim: sim.dt_binding(),
}


def run_fields(sim):
    """The `_RUN_FIELDS` of ``sim``: a `Simulation` (collective: the particle counts are summed over the
    ranks) or a finished case's result (a composite case reporting its last run), the same keys either way."""
    if isinstance(sim, Mapping):
        return {k: sim[k] for k in _RUN_FIELDS}
    return {k: get(sim) for k, get in _RUN_FIELDS.items()}


def verdict(error, tol, checks=True):
    """(passed, result) of an error against ``tol``: a bound (a fraction): (error <= tol, "pass" or
    "FAIL"); None, a report-only case: (True, "report"); `SMOKE`, a quick form without a bound of its own:
    (None, "smoke"). ``checks`` false (the case's other criteria failed) is (False, "FAIL") in every form."""
    if not checks:
        return False, "FAIL"
    if tol is None:
        return True, "report"
    if isinstance(tol, str):
        if tol != SMOKE:
            raise ValueError(f"tolerance {tol!r}: a number, None (report only) or SMOKE")
        return None, "smoke"
    ok = bool(error <= tol)
    return ok, "pass" if ok else "FAIL"


def case_result(case, quantity, error, tol, sim, t0, params, extra=None, checks=True):
    """One case's JSON-ready result: error and tolerance as fractions, the verdict, cost and parameters.

    ``tol``: the bound of ``error``, None for a report-only case or `SMOKE` for a quick form with no bound
    of its own (`verdict`; ``tolerance`` is then None); ``checks``: the case's other criteria (a lateral
    force, a shear rate, no overlap...), false fails it. ``result`` is "pass", "FAIL", "report" or "smoke";
    ``passed`` True, False, True or None (a smoke run also states its ``smoke_reason``). ``sim``: the
    `Simulation` of the (last) run, or a finished case's result (`run_fields`).
    """
    passed, result = verdict(error, tol, checks)
    res = {
        "case": case,
        "quantity": quantity,
        "error": float(error),
        "tolerance": None if tol == SMOKE else tol,
        "passed": passed,
        "result": result,
        "wall_s": round(time.perf_counter() - t0, 3),
        **run_fields(sim),
    }
    if result == "smoke":
        res["smoke_reason"] = SMOKE_REASON
    res.update(extra or {})
    res["parameters"] = params
    return res


def bind_case(name, func):
    """The `CASES` entry (comm, quick, overrides -> result) of a case func(name, comm, quick, overrides)."""
    return lambda comm, quick, overrides: func(name, comm, quick, overrides)
