#!/usr/bin/env bash
# Slurm template, restartable: sbatch --ntasks=42 jobs/slurm/run.sbatch SCENE OUT [sphve run args...]
# The first job runs SCENE into OUT; when OUT/checkpoint.h5 exists, the job continues it instead, so the
# same command, resubmitted (or with --dependency=afterany:<jobid>), carries a long run across wall-time
# limits. Slurm sends SIGUSR1 600 s before the limit (--signal); every rank checkpoints at the next step
# and stops (exit 138); the checkpoint is also written every hour of wall time, as insurance.
#SBATCH --job-name=sphve
#SBATCH --cpus-per-task=1
#SBATCH --time=48:00:00
#SBATCH --signal=USR1@600
#SBATCH --output=sphve-%j.log
set -uo pipefail
usage="usage: sbatch --ntasks=N jobs/slurm/run.sbatch SCENE OUT [sphve run args]"
case "${1:-}" in -h|--help) echo "$usage"; sed -n '2,/^[^#]/{/^#SBATCH/d;s/^# \{0,1\}//p}' "$0"; exit 0 ;; esac
[ $# -ge 2 ] || { echo "$usage" >&2; exit 2; }
cd "${SLURM_SUBMIT_DIR:-.}"
scene="$1"; out="$2"; shift 2
export NUMBA_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$PWD/.numba-cache}"   # shared, writable kernel cache
export OMPI_MCA_orte_execute_quiet=1
if [ -f "$out/checkpoint.h5" ]; then
  srun .venv/bin/sphve run --restart "$out/checkpoint.h5" --out "$out" --checkpoint-wall 3600 "$@"
else
  srun .venv/bin/sphve run "$scene" --out "$out" --checkpoint-wall 3600 "$@"
fi
rc=$?
# 138 (SIGUSR1) / 143 (SIGTERM): stopped at the limit with a checkpoint; resubmit to continue
if [ $rc -eq 138 ] || [ $rc -eq 143 ]; then echo "checkpointed at the time limit: resubmit to continue"; fi
exit $rc
