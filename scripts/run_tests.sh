#!/usr/bin/env bash
# The default test suite: the 2-rank MPI run, then the serial run (its closing line is the one CI reads).
# pytest's exit code 5 (no tests collected) counts as success only for the MPI runs' selections (a build
# without MPI tests may legitimately select none); the serial suite may not be empty.
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/mpi-env.sh
V=.venv/bin/python
export NUMBA_NUM_THREADS=1
# Guard: launcher and mpi4py must be the same MPI, otherwise every rank is a singleton and MPI tests skip.
timeout 120 mpiexec.openmpi -n 2 $V -c "from mpi4py import MPI; assert MPI.COMM_WORLD.size == 2" || {
  echo "ERROR: mpiexec.openmpi -n 2 does not give a 2-rank COMM_WORLD" >&2; exit 1; }
timeout 1800 mpiexec.openmpi -n 2 $V -m pytest --with-mpi -m "mpi and not slow" -q --color=no -p no:cacheprovider \
  --durations=15 tests
rc_mpi=$?
[ $rc_mpi -eq 5 ] && rc_mpi=0
# The 2 x 2 process grid: 4 ranks on 2 cores (oversubscribed, 1 thread each: the one exception to
# ranks x threads <= cores), only the modules that ask for 4 ranks.
timeout 900 mpiexec.openmpi -n 4 $V -m pytest --with-mpi -m "mpi and not slow" -q --color=no -p no:cacheprovider \
  tests/mpi/test_grid4_mpi.py
rc_mpi4=$?
[ $rc_mpi4 -eq 5 ] && rc_mpi4=0
# The serial suite on two worker processes of one thread each (pytest-xdist, whole modules per worker):
# most tests are a small scene and a few steps, where two processes beat one of two threads.
NUMBA_NUM_THREADS=1 timeout 1800 $V -m pytest -n 2 --dist loadfile -q --color=no -p no:cacheprovider \
  --durations=15 tests
rc_ser=$?
[ $rc_mpi -eq 0 ] || echo "ERROR: the 2-rank MPI suite failed (rc=$rc_mpi)" >&2
[ $rc_mpi4 -eq 0 ] || echo "ERROR: the 4-rank MPI test failed (rc=$rc_mpi4)" >&2
[ $rc_mpi -eq 0 ] && [ $rc_mpi4 -eq 0 ] && [ $rc_ser -eq 0 ]
