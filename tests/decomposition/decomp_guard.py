"""MPI test helpers: the world communicator fixture and a guard that aborts every rank when one rank fails.

Without the guard a rank that fails leaves the others waiting in a collective until mpiexec's timeout.
"""

import functools
import sys
import traceback

import pytest
from mpi4py import MPI


@pytest.fixture(name="comm")
def world_comm():
    """Fixture ``comm``: the world communicator, passed explicitly to the code under test."""
    return MPI.COMM_WORLD


def collective(test):
    """Wrap a collective test: an exception on any rank prints its traceback and aborts all ranks."""

    @functools.wraps(test)
    def run(*args, **kwargs):
        try:
            return test(*args, **kwargs)
        except Exception:
            world = MPI.COMM_WORLD
            if world.Get_size() == 1:
                raise
            sys.stderr.write(f"\n[rank {world.Get_rank()}] {test.__name__} failed:\n{traceback.format_exc()}")
            sys.stderr.flush()
            world.Abort(1)

    return run
