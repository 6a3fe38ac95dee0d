"""Shared fixtures and the MPI guard of every test module.

* ``comm``: the world communicator, passed explicitly to the code under test;
* ``gather``: all particles of a run on every rank, sorted by global id (to compare rank counts);
* the guard: in a multi-rank run, a test marked ``mpi`` that fails on one rank prints its traceback and
  aborts every rank (``MPI.COMM_WORLD.Abort``), so the other ranks never wait in a collective forever.
"""

import sys
import traceback

import numpy as np
import pytest


@pytest.fixture
def comm():
    from mpi4py import MPI

    return MPI.COMM_WORLD


@pytest.fixture
def gather():
    """The `gather_by_id` helper as a fixture (test modules cannot import conftest by name)."""
    return gather_by_id


def gather_by_id(sim, keys):
    """All particles of a run on every rank, rows sorted by global id: {key: array} (collective)."""
    comm = sim.decomp.comm
    out = {}
    gid = np.concatenate(comm.allgather(sim.p["gid"]))
    order = np.argsort(gid)
    out["gid"] = gid[order]
    for k in keys:
        out[k] = np.concatenate(comm.allgather(sim.p[k]))[order]
    return out


_NOT_FAILURES = (pytest.skip.Exception, pytest.xfail.Exception)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item):
    """Abort all ranks when an MPI test fails on one of them (see the module docstring)."""
    outcome = yield
    if item.get_closest_marker("mpi") is None or outcome.excinfo is None:
        return
    from mpi4py import MPI

    world = MPI.COMM_WORLD
    if world.Get_size() == 1 or issubclass(outcome.excinfo[0], _NOT_FAILURES):
        return
    sys.stderr.write(f"\n[rank {world.Get_rank()}] {item.nodeid} failed:\n"
                     + "".join(traceback.format_exception(*outcome.excinfo)))
    sys.stderr.flush()
    world.Abort(1)
