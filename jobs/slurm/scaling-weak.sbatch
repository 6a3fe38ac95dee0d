#!/usr/bin/env bash
# Weak scaling on a cluster, unchanged: N^3 particles per rank on 1, 2, 4, ... ranks up to --ntasks.
#   sbatch --ntasks=512 jobs/slurm/scaling-weak.sbatch [N [WORKLOAD [STEPS]]]
# Default N = 50 (125,000 particles per rank) of the Oldroyd-B box; writes scaling/weak-JOBID.jsonl
# (`sphve bench --json` lines) and scaling/weak-JOBID.png.
#SBATCH --job-name=sphve-weak
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=sphve-weak-%j.log
case "${1:-}" in
  -h|--help) echo "usage: sbatch --ntasks=P jobs/slurm/scaling-weak.sbatch [N [WORKLOAD [STEPS]]]"
    sed -n '2,/^[^#]/{/^#SBATCH/d;s/^# \{0,1\}//p}' "$0"; exit 0 ;;
esac
cd "${SLURM_SUBMIT_DIR:-.}"
exec bash jobs/slurm/scaling.sh weak "${1:-50}" "${2:-oldroyd-b-box}" "${3:-5}" scaling
