#!/usr/bin/env bash
# Run a scene on N local ranks with one numba thread each: jobs/local/run.sh SCENE N [sphve run args...]
set -euo pipefail
cd "$(dirname "$0")/../.."
scene="${1:?usage: jobs/local/run.sh SCENE N [args]}"; np="${2:-2}"; shift 2 || true
source scripts/mpi-env.sh
export NUMBA_NUM_THREADS=1
exec mpiexec.openmpi -n "$np" .venv/bin/sphve run "$scene" "$@"
