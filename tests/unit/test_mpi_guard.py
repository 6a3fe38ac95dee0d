"""The MPI guard of tests/conftest.py: a test that fails on one rank ends the whole job instead of leaving
the other ranks waiting in a collective (here rank 0 would wait in a Barrier forever)."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

FAILING = '''
import pytest
from mpi4py import MPI


@pytest.mark.mpi(min_size=2)
def test_fails_on_one_rank():
    world = MPI.COMM_WORLD
    assert world.rank == 0, "rank 1 fails"
    world.Barrier()  # rank 0 waits here for a rank that has failed
'''


@pytest.mark.skipif(shutil.which("mpiexec.openmpi") is None, reason="needs Open MPI's mpiexec")
def test_failing_rank_aborts_the_job(tmp_path):
    shutil.copy(Path(__file__).parents[1] / "conftest.py", tmp_path / "conftest.py")
    (tmp_path / "test_fail.py").write_text(FAILING)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1", NUMBA_NUM_THREADS="1")
    cmd = ["mpiexec.openmpi", "-n", "2", sys.executable, "-m", "pytest", "--with-mpi", "-q", "-p",
           "no:cacheprovider", str(tmp_path / "test_fail.py")]
    out = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode != 0
    assert "[rank 1] test_fail.py::test_fails_on_one_rank failed" in out.stderr, out.stderr[-2000:]
