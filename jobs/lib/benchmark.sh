# Shared by jobs/local/<benchmark>.sh and jobs/slurm/<benchmark>.sbatch (sourced, not run).
# A benchmark's cases are the lines of jobs/sweeps/<benchmark>-<size>.txt: NAME followed by the
# `sphve run` arguments of its first start (--set KEY=VALUE ..., --t-end T). Each case runs into
# OUT_ROOT/<benchmark>-<size>/NAME and is restartable: a folder with checkpoint.h5 and no .done marker
# is continued (only --t-end and --max-steps are passed again: a restart keeps the checkpointed physics); one with .done
# is skipped. A run stopped by SIGUSR1/SIGTERM (exit 138/143) leaves a checkpoint for the next piece; one
# stopped by a guard (exit 3) is marked .guard (its state is in checkpoint-guard.h5) and skipped from then on.

# sweep_file BENCH SIZE -> the path of the case table (fails when missing)
sweep_file() {
  local f="jobs/sweeps/$1-$2.txt"
  [ -f "$f" ] || { echo "no case table $f (benchmarks: rotation, migration, pair, sedimentation; sizes: small, paper)" >&2; return 2; }
  echo "$f"
}

# sweep_cases FILE -> the case lines without comments and blank lines
sweep_cases() { grep -v '^[[:space:]]*\(#\|$\)' "$1"; }

# seed_numba_cache DIR: a job's own kernel cache (no two jobs write one cache), seeded from the installed,
# warmed one so that the first step does not compile (sphve/_kernel_cache.py names it).
seed_numba_cache() {
  local dir="$1" installed
  if [ ! -d "$dir" ]; then
    installed=$("$SPHVE_PY" -c 'from sphve._kernel_cache import default_dir; print(default_dir())')
    mkdir -p "$dir"
    if [ -d "$installed" ]; then cp -r "$installed"/. "$dir"/; fi
  fi
  export NUMBA_CACHE_DIR="$dir"
}

# restart_args ARGS... -> only the --t-end/--max-steps pairs (what a restart may change)
restart_args() {
  local out=()
  while [ $# -gt 0 ]; do
    case "$1" in
      --t-end|--max-steps) out+=("$1" "$2"); shift 2 ;;
      *) shift ;;
    esac
  done
  echo "${out[@]+"${out[@]}"}"
}

# run_case LAUNCH SCENE OUT ARGS...: run or continue one case with LAUNCH (e.g. "mpiexec -n 2" or
# "srun"); extra wall-clock checkpoints every SPHVE_CHECKPOINT_WALL seconds (default 3600).
# SPHVE_EXTRA is appended to every case's arguments (e.g. "--max-steps 10" for a smoke test).
# Returns sphve's exit status; appends "START_UTC SECONDS EXIT" to OUT/pieces.log for every piece (the
# results page sums them) and writes OUT/.done when the case has reached its end.
run_case() {
  local launch="$1" scene="$2" out="$3"; shift 3
  local wall="${SPHVE_CHECKPOINT_WALL:-3600}" rc start
  # shellcheck disable=SC2086
  set -- "$@" ${SPHVE_EXTRA:-}
  if [ -f "$out/.done" ]; then echo "== $out: done, skipped"; return 0; fi
  if [ -f "$out/.guard" ]; then
    echo "== $out: stopped by a guard ($(cat "$out/.guard")); skipped: remove $out to run it again"; return 3
  fi
  mkdir -p "$out"
  start=$(date +%s)
  if [ -f "$out/checkpoint.h5" ]; then
    echo "== $out: continuing $out/checkpoint.h5"
    # shellcheck disable=SC2046
    $launch "$SPHVE_BIN" run --restart "$out/checkpoint.h5" --out "$out" --checkpoint-wall "$wall" \
      $(restart_args "$@")
  else
    echo "== $out: $scene $*"
    $launch "$SPHVE_BIN" run "$scene" --out "$out" --overwrite --checkpoint-wall "$wall" "$@"
  fi
  rc=$?
  echo "$(date -u -d "@$start" +%FT%TZ) $(( $(date +%s) - start )) $rc" >> "$out/pieces.log"
  if [ $rc -eq 0 ]; then date -u +%FT%TZ > "$out/.done"; fi
  if [ $rc -eq 3 ]; then echo "exit 3 at $(date -u +%FT%TZ), state in $out/checkpoint-guard.h5" > "$out/.guard"; fi
  if [ $rc -eq 138 ] || [ $rc -eq 143 ]; then echo "== $out: checkpointed (exit $rc); run the launcher again to continue"; fi
  return $rc
}
