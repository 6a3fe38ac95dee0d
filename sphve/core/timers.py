"""Wall-clock accumulators per phase of the step (neighbour search, density, forces, ghosts, ...)."""

import time
from contextlib import contextmanager


class PhaseTimers:
    """Sums of wall seconds per named phase; used by the run log and `sphve bench`.

    Phases may nest; each phase's time is exclusive (a nested phase's seconds are taken off the
    enclosing one), so the phase totals add up to the wall time they cover.
    """

    def __init__(self):
        self.total = {}
        self._inner = []  # per open phase: seconds spent in phases nested in it

    @contextmanager
    def __call__(self, name):
        t0 = time.perf_counter()
        self._inner.append(0.0)
        try:
            yield
        finally:
            dt = time.perf_counter() - t0
            inner = self._inner.pop()
            self.total[name] = self.total.get(name, 0.0) + dt - inner
            if self._inner:
                self._inner[-1] += dt

    def reset(self):
        """Forget all accumulated times (e.g. after the warm-up step)."""
        self.total.clear()
