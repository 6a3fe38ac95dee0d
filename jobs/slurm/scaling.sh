#!/usr/bin/env bash
# Shared body of jobs/slurm/scaling-{strong,weak}.sbatch: `sphve bench --json` at 1, 2, 4, ... ranks up to
# the job's task count (and the count itself), each worker started by srun, then the efficiency plot.
#   jobs/slurm/scaling.sh strong|weak N WORKLOAD STEPS OUTDIR
# strong: the same N^3 particles at every rank count; weak: round(N P^(1/3))^3 particles on P ranks
# (N^3 per rank). Efficiency = throughput per core over the 1-rank throughput (scripts/performance/scaling_plot.py).
set -uo pipefail
usage="usage: jobs/slurm/scaling.sh strong|weak N WORKLOAD STEPS OUTDIR (inside a Slurm allocation)"
case "${1:-}" in -h|--help) echo "$usage"; sed -n '2,/^[^#]/{/^#SBATCH/d;s/^# \{0,1\}//p}' "$0"; exit 0 ;; esac
if [ $# -ne 5 ] || { [ "$1" != strong ] && [ "$1" != weak ]; }; then echo "$usage" >&2; exit 2; fi
kind="$1"; n="$2"; workload="$3"; steps="$4"; out="$5"
max="${SLURM_NTASKS:?run inside a Slurm allocation (or set SLURM_NTASKS)}"
mkdir -p "$out"
lines="$out/$kind-${SLURM_JOB_ID:-local}.jsonl"
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$PWD/.numba-cache}"
default_launcher='srun -n {ranks} -c {threads} --exclusive'
launcher="${SPHVE_LAUNCHER:-$default_launcher}"
counts=()
p=1
while [ "$p" -lt "$max" ]; do counts+=("$p"); p=$((p * 2)); done
counts+=("$max")
for p in "${counts[@]}"; do
  side="$n"
  if [ "$kind" = weak ]; then side=$(.venv/bin/python -c "print(round($n * $p ** (1 / 3)))"); fi
  echo "== $kind: $p ranks, $side^3 particles"
  .venv/bin/sphve bench --workloads "$workload" --layouts "${p}x1" --n "$side" --steps "$steps" --json \
    --no-start-up --launcher "$launcher" \
    | grep '"s_per_step"' >> "$lines" || { echo "bench on $p ranks failed" >&2; exit 1; }
done
.venv/bin/python scripts/performance/scaling_plot.py "$lines" --png "${lines%.jsonl}.png"
