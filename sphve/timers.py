"""Wall-clock accumulators per phase of the step (neighbour search, density, forces, ghosts, ...)."""

import time
from contextlib import contextmanager


class PhaseTimers:
    """Sums of wall seconds per named phase; used by the run log and `sphve bench`."""

    def __init__(self):
        self.total = {}

    @contextmanager
    def __call__(self, name):
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.total[name] = self.total.get(name, 0.0) + time.perf_counter() - t0

    def reset(self):
        """Forget all accumulated times (e.g. after the warm-up step)."""
        self.total.clear()
