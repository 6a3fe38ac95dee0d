"""The run log: one `logging` logger ("sphve") whose records only rank 0 prints, through one filter.

Records go to stdout (errors to stderr), looked up when written so that a redirected or captured stream
is honoured. A record with ``extra={"all_ranks": True}`` is printed by every rank (prefixed by it).
`json_line` writes the `--json` rows as strict JSON.
"""

import json
import logging
import math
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

    def handleError(self, record):
        """A closed pipe (`sphve scenes | head -1`) goes up to the command, which ends quietly."""
        exc = sys.exc_info()[1]
        if isinstance(exc, BrokenPipeError):
            raise exc
        super().handleError(record)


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


def finite(value):
    """``value`` for strict JSON: non-finite floats (numpy's too, in nested dicts, lists and arrays) as None,
    numpy scalars and arrays as Python numbers and lists; strings such as a scene's "inf" are kept."""
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):  # numpy scalars and arrays
        value = value.tolist()
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def json_line(obj):
    """One `--json` row: ``obj`` as strict JSON (no NaN or Infinity, which strict readers refuse: null)."""
    return json.dumps(finite(obj), allow_nan=False)
