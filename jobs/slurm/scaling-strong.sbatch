#!/usr/bin/env bash
# Strong scaling on a cluster, unchanged: the same problem on 1, 2, 4, ... ranks up to --ntasks.
#   sbatch --ntasks=512 jobs/slurm/scaling-strong.sbatch [N [WORKLOAD [STEPS]]]
# Default N = 126 (2.0M particles, the paper's sedimentation size) of the Oldroyd-B box; writes
# scaling/strong-JOBID.jsonl (`sphve bench --json` lines) and scaling/strong-JOBID.png.
#SBATCH --job-name=sphve-strong
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=sphve-strong-%j.log
case "${1:-}" in
  -h|--help) echo "usage: sbatch --ntasks=P jobs/slurm/scaling-strong.sbatch [N [WORKLOAD [STEPS]]]"
    sed -n '2,/^[^#]/{/^#SBATCH/d;s/^# \{0,1\}//p}' "$0"; exit 0 ;;
esac
cd "${SLURM_SUBMIT_DIR:-.}"
exec bash jobs/slurm/scaling.sh strong "${1:-126}" "${2:-oldroyd-b-box}" "${3:-5}" scaling
