#!/usr/bin/env bash
# Benchmark C, two spheres passing or tumbling (Figs. 5-8) on a cluster: one case of jobs/sweeps/pair-SIZE.txt per array task.
# From the repository root: sbatch --array=0-<cases - 1> jobs/slurm/pair.sbatch [paper|small]
# `sphve plan pair-paper --ranks 42` predicts a case's time; resubmit to continue a checkpointed case.
# The figure, once every case has finished: sphve post --benchmark pair runs/pair-paper/*/ --png pair.png
#SBATCH --job-name=sphve-pair
#SBATCH --ntasks=42
#SBATCH --cpus-per-task=1
#SBATCH --time=12:00:00
#SBATCH --signal=USR1@600
#SBATCH --output=sphve-pair-%A_%a.log
source "${SLURM_SUBMIT_DIR:-.}/jobs/slurm/benchmark.sh" pair "${1:-paper}"
