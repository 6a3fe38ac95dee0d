#!/usr/bin/env bash
# Benchmark B, lateral migration (Figs. 3-4) on a cluster: one case of jobs/sweeps/migration-SIZE.txt per array task.
# From the repository root: sbatch --array=0-<cases - 1> jobs/slurm/migration.sbatch [paper|small]
# `sphve plan migration-paper --ranks 42` predicts a case's time; resubmit to continue a checkpointed case.
# The figure, once every case has finished: sphve post --benchmark migration runs/migration-paper/*/ --png migration.png
#SBATCH --job-name=sphve-migration
#SBATCH --ntasks=42
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --signal=USR1@600
#SBATCH --output=sphve-migration-%A_%a.log
source "${SLURM_SUBMIT_DIR:-.}/jobs/slurm/benchmark.sh" migration "${1:-paper}"
