"""When a run ends and why it stopped: the end time, the step limit and the stop requests (signals,
guards, a case's predicate such as "gap reached"), owned by one object (`RunControl`) that the loop asks
after every step."""

import math

from ..core.timestep import steps_to
from . import smoke


class RunControl:
    """The end of a run: ``t_end`` (simulated time), ``max_steps`` (the step count of the run in all, as
    time.max_steps), ``until`` (a predicate of the simulation, asked after every step: true ends the run)
    and the stop requests of its actions (`request_stop`: a signal). ``smoke_cap``: a smoke run
    (SPHVE_SMOKE) ends at its cap (`sphve run`, `sphve stability`); false lets the next step raise
    `smoke.SmokeStop` instead (a validation case turns it into a smoke row)."""

    def __init__(self, t_end=None, max_steps=None, until=None, smoke_cap=True):
        if t_end is None and max_steps is None and until is None:
            raise ValueError("RunControl needs t_end, max_steps or until")
        self.t_end, self.max_steps, self.until, self.smoke_cap = t_end, max_steps, until, smoke_cap
        self.end_step = None
        self.stop_reason = None  # why the run stopped before its end (a signal's name), or None
        self.stop_signal = None  # the signal number that stopped it, or None

    def start(self, sim):
        """Fix the end step from the simulation's state (its time, step count and dt)."""
        self.retime(sim)

    def retime(self, sim):
        """The end step again after the time step changed (`guards.TimeStepControl`)."""
        if self.t_end is not None:
            end = steps_to(sim, self.t_end, self.max_steps)
        else:
            end = self.max_steps if self.max_steps is not None else math.inf
        self.end_step = smoke.cap_steps(sim, end) if self.smoke_cap else end

    def request_stop(self, reason, signal=None):
        """End the run after the present step (the actions still finish: last frame, checkpoint)."""
        self.stop_reason, self.stop_signal = reason, signal

    def time_left(self, sim):
        """Simulated time to t_end (None without one)."""
        return None if self.t_end is None else self.t_end - sim.t

    def done(self, sim):
        """Whether the run ends at the simulation's present state."""
        if self.stop_reason is not None or sim.step_count >= self.end_step:
            return True
        if self.smoke_cap and smoke.reached(sim):
            return True
        return self.until is not None and bool(self.until(sim))
