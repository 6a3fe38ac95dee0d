# Body of jobs/slurm/<benchmark>.sbatch (sourced with BENCH SIZE): the array task's case of
# jobs/sweeps/BENCH-SIZE.txt (SLURM_ARRAY_TASK_ID, 0-based over the case lines; 0 outside an array), run or
# continued into ${SPHVE_RUNS:-runs}/BENCH-SIZE/NAME with srun. Slurm's --signal=USR1@600 makes every rank
# checkpoint and stop (exit 138) before the time limit, and the run also checkpoints every
# SPHVE_CHECKPOINT_WALL seconds (default 3600); resubmit the same array (or set SPHVE_REQUEUE=1 to requeue
# the task itself) to continue. Each task gets its own numba cache, seeded from the installed one.
bench="${1:?benchmark}"; size="${2:-paper}"
case "$size" in   # the usage and the header of jobs/slurm/BENCH.sbatch, nothing run
  -h|--help) echo "usage: sbatch --array=0-<cases - 1> jobs/slurm/$bench.sbatch [paper|small]"
    if [ -f "$0" ]; then sed -n '2,/^[^#]/{/^#SBATCH/d;s/^# \{0,1\}//p}' "$0"; fi; exit 0 ;;
esac
cd "${SLURM_SUBMIT_DIR:-.}" || exit 2
source jobs/lib/benchmark.sh
table=$(sweep_file "$bench" "$size") || exit 2
export SPHVE_PY="${SPHVE_PY:-.venv/bin/python}" SPHVE_BIN="${SPHVE_BIN:-.venv/bin/sphve}"
export NUMBA_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
task="${SLURM_ARRAY_TASK_ID:-0}"
line=$(sweep_cases "$table" | sed -n "$((task + 1))p")
[ -n "$line" ] || { echo "array task $task: $table has only $(sweep_cases "$table" | wc -l) cases" >&2; exit 2; }
read -r name args <<< "$line"
out="${SPHVE_RUNS:-runs}/$bench-$size/$name"
mkdir -p "$out"
seed_numba_cache "$out/.numba-cache"
# shellcheck disable=SC2086
run_case srun "$bench-$size" "$out" $args
rc=$?
if { [ $rc -eq 138 ] || [ $rc -eq 143 ]; } && [ "${SPHVE_REQUEUE:-0}" = 1 ]; then
  scontrol requeue "${SLURM_ARRAY_JOB_ID:-$SLURM_JOB_ID}${SLURM_ARRAY_TASK_ID:+_$SLURM_ARRAY_TASK_ID}"
fi
exit $rc
