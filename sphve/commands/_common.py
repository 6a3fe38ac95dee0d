"""What every command shares: the world communicator, the one-line user error, and the ends of a job (a
closed stdout, an unexpected exception)."""

import os
import sys

from .. import logs


def comm_world():
    """MPI.COMM_WORLD (imported here so that parsing the command line needs no MPI)."""
    from mpi4py import MPI

    return MPI.COMM_WORLD


def fail(comm, msg, code=2):
    """Report a user error on rank 0 as one line and exit with `code` on every rank."""
    logs.configure(comm).error(f"sphve: error: {msg}")
    sys.exit(code)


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
