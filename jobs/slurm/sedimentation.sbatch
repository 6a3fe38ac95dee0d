#!/usr/bin/env bash
# Benchmark D, 125 spheres settling in a closed box (Fig. 9) on a cluster: one case of jobs/sweeps/sedimentation-SIZE.txt per array task.
# From the repository root: sbatch --array=0-<cases - 1> jobs/slurm/sedimentation.sbatch [paper|small]
# `sphve plan sedimentation-paper --ranks 42` predicts a case's time; resubmit to continue a checkpointed case.
# The figure, once every case has finished: sphve post --benchmark sedimentation runs/sedimentation-paper/*/ --png sedimentation.png
#SBATCH --job-name=sphve-sedimentation
#SBATCH --ntasks=42
#SBATCH --cpus-per-task=1
#SBATCH --time=24:00:00
#SBATCH --signal=USR1@600
#SBATCH --output=sphve-sedimentation-%A_%a.log
source "${SLURM_SUBMIT_DIR:-.}/jobs/slurm/benchmark.sh" sedimentation "${1:-paper}"
