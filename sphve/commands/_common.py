"""What every command shares: the world communicator, the one-line user error, and the ends of a job (a
closed stdout, an unexpected exception)."""

import argparse
import math
import os
import sys

from ..run import logs


def comm_world():
    """MPI.COMM_WORLD (imported here so that parsing the command line needs no MPI)."""
    from mpi4py import MPI

    return MPI.COMM_WORLD


def fail(comm, msg, code=2):
    """Report a user error on rank 0 as one line and exit with `code` on every rank."""
    logs.configure(comm).error(f"sphve: error: {msg}")
    sys.exit(code)


class Parser(argparse.ArgumentParser):
    """argparse with sphve's user error: one line on rank 0 (`fail`), exit 2, no usage block."""

    def error(self, message):
        if message.startswith("argument ") and ": " in message:  # "argument --o: V: why" -> "--o V: why"
            name, _, rest = message[len("argument "):].partition(": ")
            message = f"{name.split('/')[-1]} {rest}"
        fail(comm_world(), f"{message} (see `{self.prog} --help`)")


def number(low, kind=int, strict=False, unit=""):
    """An argparse type: a finite ``kind`` >= ``low`` (> with ``strict``), its error naming the bound."""
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            what = "an integer" if kind is int else "a number"
            raise argparse.ArgumentTypeError(f"{text!r}: expected {what}") from None
        ok = math.isfinite(value) and (value > low if strict else value >= low)
        if not ok:
            raise argparse.ArgumentTypeError(f"{text}: must be {'>' if strict else '>='} {low}{unit}")
        return value

    parse.__name__ = kind.__name__
    return parse


def int_list(low, shape="1,2", parts=1):
    """An argparse type: comma-separated integers >= ``low`` (each of ``parts`` integers joined by 'x' when
    parts > 1, e.g. RANKSxTHREADS), as a list (of tuples)."""
    def parse(text):
        try:
            items = [tuple(int(v) for v in item.split("x")) for item in text.split(",")]
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: expected a comma-separated list like {shape}") \
                from None
        if any(len(t) != parts or min(t) < low for t in items):
            raise argparse.ArgumentTypeError(f"{text!r}: expected a comma-separated list like {shape}, "
                                             f"every number >= {low}")
        return items if parts > 1 else [t[0] for t in items]

    parse.__name__ = "list"
    return parse


def float_list(shape="1,1.5"):
    """An argparse type: comma-separated finite numbers > 0, as a list."""
    def parse(text):
        try:
            items = [float(v) for v in text.split(",")]
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: expected a comma-separated list like {shape}") \
                from None
        if not all(math.isfinite(v) and v > 0 for v in items):
            raise argparse.ArgumentTypeError(f"{text!r}: expected a comma-separated list like {shape}, "
                                             "every number finite and > 0")
        return items

    parse.__name__ = "list"
    return parse


def without_launch_options(argv):
    """A command line without its --ranks/--launcher options (either `--opt V` or `--opt=V`): what the
    launched ranks run."""
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
        elif a in ("--ranks", "--launcher"):
            skip = True
        elif not a.startswith(("--ranks=", "--launcher=")):
            out.append(a)
    return out


def closed_stdout(comm):
    """End a command whose reader has gone quietly with 141 (128 + SIGPIPE, as a process killed by the closed
    pipe); stdout is pointed at /dev/null for the flush at exit, and several ranks end together."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (AttributeError, OSError, ValueError):  # no file descriptor (a captured stream): nothing to flush
        pass
    if comm.Get_size() > 1:
        comm.Abort(141)
    return 141


def abort_job(comm, exc):
    """Print the traceback with the rank, then MPI Abort (several ranks) or exit 1 (one)."""
    import traceback

    rank, size = comm.Get_rank(), comm.Get_size()
    sys.stderr.write(f"sphve: rank {rank} of {size}: unexpected {type(exc).__name__}: {exc}\n")
    traceback.print_exc(file=sys.stderr)
    sys.stderr.flush()
    if size > 1:
        comm.Abort(1)
    sys.exit(1)


def print_table(comm, path, table):
    """`--table FILE`: print ``table(rows)`` (Markdown lines) of the JSON lines in ``path``; exit 2 naming the
    file when it cannot be read."""
    from ..analysis.tables import read_rows

    try:
        rows = read_rows(path)
    except (OSError, ValueError) as exc:
        fail(comm, f"--table {path}: {exc}")
    for line in table(rows):
        logs.get().info(line)
    return 0
