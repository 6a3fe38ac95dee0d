"""Shared fixtures: the world communicator and helpers to compare runs across rank counts."""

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
