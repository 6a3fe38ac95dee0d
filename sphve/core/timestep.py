"""Time-step limits (physics.md 7.2) and the choice of dt, with the name of the limit that binds.

`scene_timestep` is the one place the dt and the step count of a run of a scene are decided: `sphve plan`
(`resources.plan`) and `Simulation` both take them from it, so the plan states what the run takes.
"""

import dataclasses
import math
from dataclasses import dataclass

from ..scene.schema import DT_FACTOR_KEYS
from .model import max_surface_speed

#: Morris et al. (1997)'s constants of the sound (CFL), viscous-diffusion and acceleration limits (physics.md
#: 7.2); a scene scales each by its `time.*_factor` (1 by default: these constants).
SOUND = 0.25
VISCOUS = 0.125
ACCELERATION = 0.25


def factor_overrides(f):
    """The scene overrides that scale every limit of the automatic dt by ``f`` (so dt = f x the binding
    limit): `sphve study --dt-factors` and scripts/studies/dt_factors.py."""
    return [f"time.{k}={f:g}" for k in DT_FACTOR_KEYS]


def acceleration_limit(h, max_accel, factor=1.0):
    """factor 0.25 sqrt(h / max|a|) (inf without acceleration)."""
    return factor * ACCELERATION * math.sqrt(h / max_accel) if max_accel > 0 else math.inf


class TimeStepError(ValueError):
    """A fixed time step above the stability limits, without time.force_dt."""


@dataclass(frozen=True)
class TimeStep:
    """The chosen dt, every limit that was considered, and which one set dt."""

    dt: float
    limits: dict
    binding: str
    forced: bool = False
    steps: int | None = None  # `scene_timestep`: the steps to the scene's t_end at dt (time.max_steps caps)

    def describe(self):
        """One line for the run log: dt, the binding limit and the others."""
        others = ", ".join(f"{k}={v:.3e}" for k, v in sorted(self.limits.items(), key=lambda kv: kv[1]))
        how = "fixed (forced above the limits)" if self.forced else ("fixed" if self.binding == "fixed"
                                                                    else f"set by the {self.binding} limit")
        return f"dt = {self.dt:.4e} {how}; limits: {others}"


def stability_limits(scene, max_speed=0.0, max_accel=0.0):
    """Every dt limit of the scene: sound CFL, viscous, polymer, relaxation and acceleration, each of the
    first four scaled by its `time.*_factor`.

    The acceleration limit uses the larger of the body force and `max_accel` (the largest particle
    acceleration seen, e.g. at an impulsive start).
    """
    fl, tm = scene.fluid, scene.time
    h = scene.domain.r_cut * scene.domain.dx / 3.0
    lim = {
        "sound": tm.sound_factor * SOUND * h / (fl.c_s + max_speed),  # Morris 1997 CFL
        "viscous": tm.viscous_factor * VISCOUS * h * h * fl.rho / fl.eta_s,  # Morris 1997 (solvent)
    }
    if fl.polymer:
        # Polymer modes: overdamped ones diffuse with eta_p, underdamped ones are elastic shear waves of
        # speed c_e = sqrt(eta_p/(rho lambda)); the physical limit is the looser of the two.
        c_e = math.sqrt(fl.eta_p / (fl.rho * fl.relaxation_time))
        lim["polymer"] = tm.polymer_factor * max(VISCOUS * h * h * fl.rho / fl.eta_p, SOUND * h / c_e)
        lim["relaxation"] = 0.1 * fl.relaxation_time  # explicit relaxation term: dt << lambda
    g = max(math.sqrt(sum(b * b for b in fl.body_force)), max_accel)
    if g > 0:
        lim["acceleration"] = acceleration_limit(h, g, tm.acceleration_factor)
    return lim


def choose_dt(scene, max_speed=0.0, max_accel=0.0):
    """dt from the scene: the tightest limit (rounded down so t_end is a whole number of steps) or time.dt.

    A fixed time.dt above the tightest limit is refused unless time.force_dt is true.
    """
    lim = stability_limits(scene, max_speed, max_accel)
    binding = min(lim, key=lim.get)
    dt_max = lim[binding]
    t_end = scene.time.t_end
    if scene.time.dt > 0:
        dt = scene.time.dt
        if dt > dt_max * (1 + 1e-12):
            if not scene.time.force_dt:
                raise TimeStepError(
                    f"time.dt = {dt:g} exceeds the stability limit {dt_max:.4e} set by the {binding} limit; "
                    "set time.force_dt = true to run anyway")
            return TimeStep(dt, lim, binding, forced=True)
        return TimeStep(dt, lim, "fixed")
    nsteps = max(1, math.ceil(t_end / dt_max - 1e-9))
    return TimeStep(t_end / nsteps, lim, binding)


def scene_timestep(scene, max_accel=0.0):
    """The time step a run of ``scene`` takes from its start: `choose_dt` with the fastest solid surface
    of the scene (walls, sphere motion, Lees-Edwards images: `model.max_surface_speed`) in the sound
    limit, and ``steps``, the step count to time.t_end (capped at time.max_steps). `resources.plan` and
    `Simulation` both call it; ``max_accel`` is the initial accelerations' share, which only a run knows
    (`Simulation.initialise`: it may tighten an automatic dt)."""
    ts = choose_dt(scene, max_speed=max_surface_speed(scene), max_accel=max_accel)
    return dataclasses.replace(ts, steps=count_steps(ts.dt, scene.time.t_end, scene.time.max_steps or None))


def count_steps(dt, t_end, max_steps=None, t=0.0, step=0):
    """The step count at which a run at ``dt`` from time ``t`` at step ``step`` to ``t_end`` (capped at
    ``max_steps`` steps in all; None: no cap) ends; a millionth of a step short of t_end counts as there."""
    nsteps = step + max(0, math.ceil((t_end - t) / dt - 1e-6))
    return nsteps if max_steps is None else min(nsteps, max_steps)


def overshoot(sim, t_end, nsteps):
    """How far past ``t_end`` the run's step ``nsteps`` ends at the simulation's dt (None when it ends at
    t_end within a millionth of a step, before it, or when a step cap ends it first)."""
    past = sim.t + (nsteps - sim.step_count) * sim.dt - t_end
    return past if past > 1e-6 * sim.dt else None


def steps_to(sim, t_end, max_steps):
    """`count_steps` from the simulation's present state (time, step count, dt)."""
    return count_steps(sim.dt, t_end, max_steps, sim.t, sim.step_count)
