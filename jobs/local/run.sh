#!/usr/bin/env bash
# Run a scene on N local ranks with one numba thread each: jobs/local/run.sh SCENE N [sphve run args...]
# Continue a stopped or killed run: jobs/local/run.sh --restart OUT/checkpoint.h5 N --out OUT [args...]
# Ctrl-C ends every rank; `kill -USR1 <mpiexec pid>` checkpoints and stops cleanly (exit 138).
set -euo pipefail
usage="usage: jobs/local/run.sh SCENE N [sphve run args] | jobs/local/run.sh --restart CHECKPOINT N [args]"
case "${1:-}" in   # the arguments after N are sphve run's (its own --help among them)
  -h|--help) echo "$usage"; sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0 ;;
  ""|--restart) [ $# -ge 2 ] || { echo "$usage" >&2; exit 2; } ;;
esac
cd "$(dirname "$0")/../.."
first="$1"
if [ "$first" = "--restart" ]; then
  target=(--restart "$2"); np="${3:-2}"; shift $(( $# < 3 ? $# : 3 ))
else
  target=("$first"); np="${2:-2}"; shift $(( $# < 2 ? $# : 2 ))
fi
source scripts/mpi-env.sh
export NUMBA_NUM_THREADS=1
exec mpiexec.openmpi -n "$np" .venv/bin/sphve run "${target[@]}" "$@"
