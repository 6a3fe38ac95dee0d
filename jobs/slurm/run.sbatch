#!/usr/bin/env bash
# Slurm template: sbatch --ntasks=42 jobs/slurm/run.sbatch SCENE [sphve run args...]
#SBATCH --job-name=sphve
#SBATCH --cpus-per-task=1
#SBATCH --time=48:00:00
#SBATCH --output=sphve-%j.log
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
scene="${1:?usage: sbatch jobs/slurm/run.sbatch SCENE [args]}"; shift
export NUMBA_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$PWD/.numba-cache}"   # shared, writable kernel cache
srun .venv/bin/sphve run "$scene" --out "out-$SLURM_JOB_ID" "$@"
