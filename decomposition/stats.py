"""Counts and times of what a rank sends, by kind (ghost halo, migration, collectives): the inputs of a
latency-bandwidth model of the step (scripts/performance/comm_counts.py and scaling_model.py) and of the
per-rank breakdown of where a parallel step waits."""

import time
from dataclasses import asdict, dataclass, fields


class _Call:
    """Times one MPI call (the ``with`` block) into its kind's seconds; in probe mode a Barrier first,
    whose time is the wait for the slowest rank, so the block's own time is the transfer alone."""

    __slots__ = ("stats", "kind", "comm", "t0")

    def __init__(self, stats, kind, comm):
        self.stats, self.kind, self.comm = stats, kind, comm

    def __enter__(self):
        if self.stats.probe and self.comm is not None:
            t = time.perf_counter()
            self.comm.Barrier()
            name = f"{self.kind}_wait_seconds"
            setattr(self.stats, name, getattr(self.stats, name) + time.perf_counter() - t)
        self.t0 = time.perf_counter()
        return self

    def __exit__(self, *exc):
        name = f"{self.kind}_seconds"
        setattr(self.stats, name, getattr(self.stats, name) + time.perf_counter() - self.t0)
        return False


@dataclass
class CommStats:
    """Messages, bytes and seconds of this rank's MPI calls since the last reset. Halo: one message per
    non-local stage of each exchange (positions at set-up, every refresh and every put); migration: the
    rows that left and the number of ranks they went to; collectives: reductions, gathers, the migration's
    Alltoall and Alltoallv. ``*_seconds``: the time inside the calls (waiting for the partner included);
    with ``probe`` set, every call is preceded by a Barrier and ``*_wait_seconds`` holds the time in it
    (a diagnostic: it adds a synchronisation to every call)."""

    halo_messages: int = 0
    halo_bytes: int = 0
    migrations: int = 0
    migration_rows: int = 0
    migration_bytes: int = 0
    migration_peers: int = 0
    collectives: int = 0
    collective_bytes: int = 0
    halo_seconds: float = 0.0
    collective_seconds: float = 0.0
    halo_wait_seconds: float = 0.0
    collective_wait_seconds: float = 0.0
    probe: bool = False

    def halo(self, nbytes, comm=None):
        """Count one halo message of ``nbytes``; use as ``with stats.halo(n, comm): <the MPI call>``."""
        self.halo_messages += 1
        self.halo_bytes += int(nbytes)
        return _Call(self, "halo", comm)

    def collective(self, nbytes, comm=None):
        """Count one collective of ``nbytes`` (this rank's contribution); ``with`` it to time the call."""
        self.collectives += 1
        self.collective_bytes += int(nbytes)
        return _Call(self, "collective", comm)

    def reset(self):
        """Zero every count and time (``probe`` stays as it is)."""
        for f in fields(self):
            if f.name != "probe":
                setattr(self, f.name, type(getattr(self, f.name))(0))

    def as_dict(self):
        out = asdict(self)
        out.pop("probe")
        return out
