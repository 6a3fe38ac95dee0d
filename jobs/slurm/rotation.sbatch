#!/usr/bin/env bash
# Benchmark A, sphere rotation against De (Fig. 2) on a cluster: one case of jobs/sweeps/rotation-SIZE.txt per array task.
# From the repository root: sbatch --array=0-<cases - 1> jobs/slurm/rotation.sbatch [paper|small]
# `sphve plan rotation-paper --ranks 42` predicts a case's time; resubmit to continue a checkpointed case.
# The figure, once every case has finished: sphve post --benchmark rotation runs/rotation-paper/*/ --png rotation.png
#SBATCH --job-name=sphve-rotation
#SBATCH --ntasks=42
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --signal=USR1@600
#SBATCH --output=sphve-rotation-%A_%a.log
source "${SLURM_SUBMIT_DIR:-.}/jobs/slurm/benchmark.sh" rotation "${1:-paper}"
