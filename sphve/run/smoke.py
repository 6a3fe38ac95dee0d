"""The shortened form of every command: `SPHVE_SMOKE=STEPS` caps each simulation at STEPS steps and coarsens
any scene above `SPHVE_SMOKE_PARTICLES` lattice sites (default 50,000), so that the commands the README
and docs print run to their ends in seconds (tests/unit/test_docs_commands.py). Results of such a run
are marked as smoke runs and judge nothing.
"""

import math
import os

ENV_STEPS = "SPHVE_SMOKE"
ENV_PARTICLES = "SPHVE_SMOKE_PARTICLES"
DEFAULT_PARTICLES = 50_000
#: the coarsening never takes a sphere below this many lattice spacings per radius
MIN_RADIUS_CELLS = 2.5
#: candidate coarsening factors of dx, smallest first (each must keep every extent a multiple of dx)
FACTORS = (1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0)


class SmokeStop(Exception):
    """A simulation reached the step cap of a smoke run (`SPHVE_SMOKE`); ``summary`` holds what a result
    row reports of its simulation (the same on every rank: every rank stops at the same step)."""

    def __init__(self, message, summary):
        super().__init__(message)
        self.summary = summary


def _positive_int(name):
    text = os.environ.get(name, "").strip()
    if not text:
        return None
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise ValueError(f"environment {name}={text!r}: must be an integer >= 1")
    return value


def steps():
    """The step cap of a smoke run (None outside one)."""
    return _positive_int(ENV_STEPS)


def active():
    """Whether this process runs in the shortened form."""
    return steps() is not None


def end_step(sim):
    """The step at which a smoke run of ``sim`` stops: the cap counted from where the simulation began (a
    restart from a checkpoint gets its own STEPS), or None outside a smoke run."""
    cap = steps()
    if cap is None:
        return None
    return sim.first_step + cap


def reached(sim):
    """Whether ``sim`` has taken its smoke run's steps (always False outside a smoke run)."""
    end = end_step(sim)
    return end is not None and sim.step_count >= end


def check(sim):
    """Raise SmokeStop when ``sim`` is to take a step beyond its smoke run's cap (`Simulation.step`)."""
    if reached(sim):
        from ..validation.report import run_fields  # what every result row states of its simulation

        summary = {**run_fields(sim), "t": sim.t}
        raise SmokeStop(f"smoke run ({ENV_STEPS}={steps()}): stopped after {sim.step_count} steps at t = "
                        f"{sim.t:.6g}", summary)


def result(exc, t0, **fields):
    """A result row of a case cut short by ``exc`` (a SmokeStop): its simulation's summary, the wall time
    since ``t0`` (time.perf_counter), ``result = "smoke"``, no verdict (``passed`` None) and NaN for every
    error (written as null in JSON)."""
    import time

    row = {**fields, **exc.summary, "result": "smoke", "passed": None,
           "wall_s": round(time.perf_counter() - t0, 3)}
    row.setdefault("error", math.nan)
    return row


def cap_steps(sim, nsteps):
    """A loop's planned end step, capped by the smoke run's."""
    end = end_step(sim)
    return nsteps if end is None else min(nsteps, end)


def max_particles():
    """The lattice-site budget of a smoke run's scenes (None outside a smoke run)."""
    if not active():
        return None
    value = _positive_int(ENV_PARTICLES)
    return DEFAULT_PARTICLES if value is None else value


def coarsening(size, dx, radii):
    """The smallest factor of FACTORS by which dx may grow so that the lattice of ``size`` has at most
    max_particles() sites, every extent stays a multiple of dx and no sphere falls below MIN_RADIUS_CELLS;
    the largest admissible factor when none reaches the budget, 1.0 when none is admissible or needed."""
    budget = max_particles()
    sites = math.prod(round(s / dx) for s in size)
    if budget is None or sites <= budget:
        return 1.0
    best = 1.0
    for k in FACTORS:
        cells = [s / (k * dx) for s in size]
        if any(abs(c - round(c)) > 1e-6 * max(1.0, c) or round(c) < 4 for c in cells):
            continue
        if radii and min(radii) / (k * dx) < min(MIN_RADIUS_CELLS, min(radii) / dx):
            continue
        best = k
        if math.prod(round(c) for c in cells) <= budget:
            break
    return best


def coarsen(data):
    """Coarsen a raw scene mapping in place for a smoke run (domain.dx times `coarsening`); returns the
    factor (1.0: unchanged)."""
    domain = data.get("domain")
    if not active() or not isinstance(domain, dict):
        return 1.0
    size, dx = domain.get("size"), domain.get("dx")
    if not (isinstance(size, list) and len(size) == 3 and isinstance(dx, (int, float)) and dx > 0
            and all(isinstance(s, (int, float)) and s > 0 for s in size)):
        return 1.0  # not a well-formed domain: the loader names the problem
    spheres = data.get("spheres", [])
    spheres = spheres if isinstance(spheres, list) else [spheres]
    radii = [s["radius"] for s in spheres
             if isinstance(s, dict) and isinstance(s.get("radius"), (int, float))]
    susp = data.get("suspension")
    if isinstance(susp, dict) and isinstance(susp.get("radius"), (int, float)):
        radii.append(susp["radius"])
    k = coarsening(size, float(dx), radii)
    if k != 1.0:
        domain["dx"] = float(dx) * k
    return k


def own_sizes(**sizes):
    """For a measurement script whose own arguments set its cost (particles per side, rounds, steps): in a
    smoke run, each of ``sizes`` (name -> (asked, smoke value)) takes the smaller of the two and the step
    cap is lifted for this process, its cost being bounded by those sizes; says so on stdout. Returns the
    sizes to use (the asked ones outside a smoke run)."""
    if not active():
        return {k: asked for k, (asked, _) in sizes.items()}
    os.environ.pop(ENV_STEPS, None)
    out = {k: min(asked, small) for k, (asked, small) in sizes.items()}
    print(f"smoke run ({ENV_STEPS}): " + ", ".join(f"{k} {v}" for k, v in out.items()), flush=True)
    return out
