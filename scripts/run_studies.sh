#!/usr/bin/env bash
# The error-against-run-time studies of docs/accuracy.md, on 2 ranks, both models on the same axes:
#   bash scripts/run_studies.sh [CASE ...]      (default: every case below; about two hours on 2 cores)
# Each writes docs/accuracy/study-CASE[-TAG].{csv,md,png} and its JSON lines to docs/accuracy/*.jsonl.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/mpi-env.sh
export NUMBA_NUM_THREADS=1
OUT=docs/accuracy
mkdir -p "$OUT"
run() {  # run CASE TAG [sphve study args...]
  local case=$1 tag=$2; shift 2
  timeout 7200 mpiexec.openmpi -n 2 .venv/bin/sphve study "$case" --models sphve,paper --json --out "$OUT" \
    ${tag:+--tag "$tag"} "$@" | grep '^{' > "$OUT/study-$case${tag:+-$tag}.jsonl"
}
cases=("$@")
[ ${#cases[@]} -eq 0 ] && cases=(couette-startup poiseuille-startup sphere-rotation-newtonian periodic-array-drag squeeze-pair
  sphere-rotation-de1 lever cutoff)
for c in "${cases[@]}"; do
  case "$c" in
    cutoff)  # the lubrication cut-off: 1 dx against the default 2 dx (squeeze-pair, default model)
      timeout 3600 mpiexec.openmpi -n 2 .venv/bin/sphve study squeeze-pair --models sphve \
        --set lubrication.cutoff=1.0 --json --out "$OUT" --tag cutoff1 | grep '^{' > "$OUT/study-squeeze-pair-cutoff1.jsonl" ;;
    lever)  # the sound speed: Ma = 0.02 (c_s = 50) against the default Ma = 0.1 (c_s = 10)
      timeout 3600 mpiexec.openmpi -n 2 .venv/bin/sphve study couette-startup --res 10,20,40 --models sphve \
        --set fluid.c_s=50 --json --out "$OUT" --tag ma0.02 | grep '^{' > "$OUT/study-couette-startup-ma0.02.jsonl" ;;
    *) run "$c" "" ;;
  esac
done
