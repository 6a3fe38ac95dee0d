"""The run log: one `logging` logger ("sphve") whose records only rank 0 prints, through one filter.

Records go to stdout (errors to stderr), looked up when written so that a redirected or captured stream
is honoured. A record with ``extra={"all_ranks": True}`` is printed by every rank (prefixed by it).
"""

import logging
import sys

LOGGER = "sphve"


class RankFilter(logging.Filter):
    """Pass the records of rank 0, and those marked ``all_ranks`` (prefixed with the rank)."""

    def __init__(self, rank):
        super().__init__()
        self.rank = rank

    def filter(self, record):
        if getattr(record, "all_ranks", False):
            record.msg = f"[rank {self.rank}] {record.msg}"
            return True
        return self.rank == 0


class _Stream(logging.StreamHandler):
    """A StreamHandler that writes to the current sys.stdout (or sys.stderr for errors)."""

    def __init__(self, errors):
        super().__init__()
        self.errors = errors

    @property
    def stream(self):
        return sys.stderr if self.errors else sys.stdout

    @stream.setter
    def stream(self, value):  # logging.StreamHandler.__init__ assigns it; the property decides
        pass


def configure(comm, level=logging.INFO):
    """Set up the "sphve" logger for this rank of ``comm`` (idempotent); returns it."""
    log = logging.getLogger(LOGGER)
    log.setLevel(level)
    log.propagate = False
    rank = comm.Get_rank()
    if getattr(log, "_sphve_rank", None) != rank:
        for h in list(log.handlers):
            log.removeHandler(h)
        out, err = _Stream(False), _Stream(True)
        out.addFilter(lambda r: r.levelno < logging.ERROR)
        err.setLevel(logging.ERROR)
        for h in (out, err):
            h.setFormatter(logging.Formatter("%(message)s"))
            h.addFilter(RankFilter(rank))
            log.addHandler(h)
        log._sphve_rank = rank
    return log


def get():
    """The "sphve" logger (configure it once per process with `configure`)."""
    return logging.getLogger(LOGGER)
