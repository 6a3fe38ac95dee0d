#!/usr/bin/env bash
# One of the paper's four benchmarks on local ranks, every case of its table (jobs/sweeps/BENCH-SIZE.txt)
# in turn, then its figure with `sphve post`:
#   jobs/local/benchmark.sh BENCH [--size small|paper] [-n RANKS] [--piece SECONDS] [--out ROOT] [CASE ...]
# BENCH: rotation, migration, pair or sedimentation (jobs/local/<BENCH>.sh is this with BENCH given).
# --piece S stops the running case with SIGUSR1 after S seconds (it checkpoints and exits 138) and ends
# the launcher: run the same command again to continue. Finished cases are skipped, so a long table runs
# in restartable pieces. Cases named on the command line run alone (default: all, in table order). A case
# that a guard stopped (exit 3) is marked .guard and skipped from then on; the others still run, the figure
# is drawn, and the launcher exits 3.
set -uo pipefail
usage="usage: jobs/local/benchmark.sh BENCH [--size small|paper] [-n RANKS] [--piece S] [--out ROOT] [CASE ...]"
for a in "$@"; do   # -h/--help anywhere: the usage and this header, nothing run
  case "$a" in -h|--help) echo "$usage"; sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0 ;; esac
done
[ $# -gt 0 ] || { echo "$usage" >&2; exit 2; }
cd "$(dirname "$0")/../.."
bench="$1"
shift
size=small; np=2; piece=0; root=runs; only=()
while [ $# -gt 0 ]; do
  case "$1" in
    --size) size="$2"; shift 2 ;;
    -n) np="$2"; shift 2 ;;
    --piece) piece="$2"; shift 2 ;;
    --out) root="$2"; shift 2 ;;
    -*) echo "unknown option $1" >&2; echo "$usage" >&2; exit 2 ;;
    *) only+=("$1"); shift ;;
  esac
done
source jobs/lib/benchmark.sh
table=$(sweep_file "$bench" "$size") || exit 2
export SPHVE_PY=.venv/bin/python SPHVE_BIN=.venv/bin/sphve
source scripts/mpi-env.sh
export NUMBA_NUM_THREADS=1
dir="$root/$bench-$size"
mkdir -p "$dir"
# the kernel cache is a dot folder, outside the runs/BENCH-SIZE/*/ glob of `sphve post --benchmark`
if [ -d "$dir/numba-cache" ] && [ ! -e "$dir/.numba-cache" ]; then mv "$dir/numba-cache" "$dir/.numba-cache"; fi
seed_numba_cache "$dir/.numba-cache"
launch="mpiexec.openmpi -n $np"
if [ "$piece" != 0 ]; then launch="timeout --preserve-status -s USR1 $piece $launch"; fi
rc=0
guarded=0
# the shortened form (SPHVE_SMOKE, sphve/run/smoke.py: a few steps per run) runs the table's first case only
# unless cases are named
if [ -n "${SPHVE_SMOKE:-}" ] && [ ${#only[@]} -eq 0 ]; then
  only=("$(sweep_cases "$table" | head -1 | awk '{print $1}')")
  echo "== smoke run (SPHVE_SMOKE=$SPHVE_SMOKE): the first case only, ${only[0]}"
fi
while read -r name args <&3; do   # fd 3: mpiexec would swallow stdin
  if [ ${#only[@]} -gt 0 ] && [[ ! " ${only[*]} " == *" $name "* ]]; then continue; fi
  start=$(date +%s)
  # shellcheck disable=SC2086
  run_case "$launch" "$bench-$size" "$dir/$name" $args < /dev/null; rc=$?
  echo "== $dir/$name: exit $rc after $(( $(date +%s) - start )) s"
  # a case stopped by a guard (exit 3) is a result to look at, not a reason to stop the sweep
  if [ $rc -eq 3 ]; then guarded=1; rc=0; continue; fi
  [ $rc -eq 0 ] || break
done 3< <(sweep_cases "$table")
if [ $rc -eq 0 ]; then
  .venv/bin/sphve post --benchmark "$bench" "$dir"/*/bodies.h5 --png "$dir/$bench.png" || rc=$?
fi
if [ $rc -eq 0 ] && [ $guarded -eq 1 ]; then rc=3; fi
exit $rc
