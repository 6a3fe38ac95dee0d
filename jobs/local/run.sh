#!/usr/bin/env bash
# Run a scene on N local ranks with one numba thread each: jobs/local/run.sh SCENE N [sphve run args...]
# Continue a stopped or killed run: jobs/local/run.sh --restart OUT/checkpoint.h5 N --out OUT [args...]
# Ctrl-C ends every rank; `kill -USR1 <mpiexec pid>` checkpoints and stops cleanly (exit 138).
set -euo pipefail
cd "$(dirname "$0")/../.."
first="${1:?usage: jobs/local/run.sh SCENE N [args] | jobs/local/run.sh --restart CHECKPOINT N [args]}"
if [ "$first" = "--restart" ]; then
  target=(--restart "${2:?checkpoint}"); np="${3:-2}"; shift 3 || true
else
  target=("$first"); np="${2:-2}"; shift 2 || true
fi
source scripts/mpi-env.sh
export NUMBA_NUM_THREADS=1
exec mpiexec.openmpi -n "$np" .venv/bin/sphve run "${target[@]}" "$@"
