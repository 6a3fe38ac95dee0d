"""SIGTERM and SIGUSR1 during a run: noted by a handler, acted on at the next step by every rank together.

A batch scheduler sends SIGTERM at its limit (Slurm after ``--signal=USR1@T`` sends SIGUSR1 T seconds
before it); Open MPI's mpiexec forwards SIGUSR1 to every rank, and on SIGTERM gives the ranks a few
seconds before SIGKILL. The handler only records the signal; the checkpoint action combines the records
of all ranks at the next step (one small Allreduce), so all ranks checkpoint and stop together.
"""

import signal
import threading

CAUGHT = (signal.SIGTERM, signal.SIGUSR1)


class StopSignals:
    """Records SIGTERM and SIGUSR1 while installed (a context manager); ``pending`` lists them as flags."""

    def __init__(self):
        self.seen = {s: False for s in CAUGHT}
        self._old = {}

    def _handle(self, signum, frame):
        self.seen[signum] = True

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():  # handlers only install there
            for s in CAUGHT:
                self._old[s] = signal.signal(s, self._handle)
        return self

    def __exit__(self, *exc):
        for s, old in self._old.items():
            signal.signal(s, old)
        self._old = {}
        return False

    def flags(self):
        """[SIGTERM seen, SIGUSR1 seen] as 0/1 (summed over ranks by the caller)."""
        return [int(self.seen[s]) for s in CAUGHT]


def name_of(signum):
    """'SIGTERM' for signal.SIGTERM."""
    return signal.Signals(signum).name
