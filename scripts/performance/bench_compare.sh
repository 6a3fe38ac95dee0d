#!/usr/bin/env bash
# sphve bench beside the compiled C reference (../shared/bench/sph_ref.c), same workload, same minute:
# REPS alternating rounds of C (1 and 2 OpenMP threads) and sphve (1x1, 2x1, 1x2), then medians, the
# single-core ratio and both codes' parallel efficiencies (the C figures show what the machine allows
# at that moment). Usage: scripts/performance/bench_compare.sh [N_SIDE] [REPS]
set -euo pipefail
cd "$(dirname "$0")/../.."
n="${1:-50}"; reps="${2:-5}"
ref_src="${REF_SRC:-../shared/bench/sph_ref.c}"
ref_bin="${TMPDIR:-/tmp}/sph_ref"
[ -x "$ref_bin" ] || gcc -O3 -march=native -fopenmp -fno-math-errno -o "$ref_bin" "$ref_src" -lm
source scripts/mpi-env.sh
out="${TMPDIR:-/tmp}/bench_compare.$$"
: > "$out"
for _ in $(seq "$reps"); do
  for t in 1 2; do
    OMP_NUM_THREADS=$t "$ref_bin" "$n" 5 | head -1 | sed -n "s/.* pps=\([0-9.e+]*\).*/ref_$t \1/p" >> "$out"
  done
  .venv/bin/sphve bench --n "$n" --steps 5 --layouts 1x1,2x1,1x2 --workloads oldroyd-b-box --json --no-start-up \
    | .venv/bin/python -c '
import json, sys
for line in sys.stdin:
    r = json.loads(line)
    if "particle_steps_per_s" in r:
        print("sphve_%dx%d" % (r["ranks"], r["threads"]), r["particle_steps_per_s"])' >> "$out"
done
.venv/bin/python - "$out" <<'PY'
import statistics, sys
rows = {}
for ln in open(sys.argv[1]):
    k, v = ln.split()
    rows.setdefault(k, []).append(float(v))
med = {k: statistics.median(v) for k, v in rows.items()}
for k in ("ref_1", "ref_2", "sphve_1x1", "sphve_2x1", "sphve_1x2"):
    print(f"{k:10s} {[round(v) for v in rows[k]]} -> median {med[k]:.3e} particle-steps/s")
print(f"ratio sphve 1x1 / C reference 1 thread = {med['sphve_1x1'] / med['ref_1']:.3f}")
print(f"parallel efficiency: C 2 threads {med['ref_2'] / (2 * med['ref_1']):.3f}, "
      f"sphve 2x1 {med['sphve_2x1'] / (2 * med['sphve_1x1']):.3f}, sphve 1x2 {med['sphve_1x2'] / (2 * med['sphve_1x1']):.3f}")
PY
rm -f "$out"
