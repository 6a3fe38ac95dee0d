"""When something happens during a run: every so much simulated time, every N steps, every so many wall
seconds. Output writers, checkpoints and progress lines are actions on triggers (`runner`)."""

import time


class Every:
    """Fires when any of its given cadences is due: simulated time ``time``, ``steps`` steps, ``wall``
    seconds. The first firing is at the start (t = 0, step 0) unless ``at_start`` is false."""

    def __init__(self, time=None, steps=None, wall=None, at_start=True):
        if time is None and steps is None and wall is None:
            raise ValueError("Every needs at least one of time, steps, wall")
        for name, value in (("time", time), ("steps", steps), ("wall", wall)):
            if value is not None and not value > 0:
                raise ValueError(f"Every({name}={value!r}): must be > 0")
        self.time, self.steps, self.wall = time, steps, wall
        self.next_time = 0.0 if at_start else (time or 0.0)
        self.next_step = 0 if at_start else (steps or 0)
        self.next_wall = None

    def due(self, sim):
        """Whether the trigger fires at the simulation's current state."""
        if self.time is not None and sim.t >= self.next_time - 1e-9 * sim.dt:
            return True
        if self.steps is not None and sim.step_count >= self.next_step:
            return True
        if self.wall is not None:
            now = time.perf_counter()
            if self.next_wall is None:
                self.next_wall = now + self.wall
            return now >= self.next_wall
        return False

    def fired(self, sim):
        """Schedule the next firing after one at the current state."""
        if self.time is not None:
            while self.next_time <= sim.t + 1e-9 * sim.dt:
                self.next_time += self.time
        if self.steps is not None:
            while self.next_step <= sim.step_count:
                self.next_step += self.steps
        if self.wall is not None:
            self.next_wall = time.perf_counter() + self.wall
