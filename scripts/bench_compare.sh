#!/usr/bin/env bash
# sphve bench beside the compiled C reference (../shared/bench/sph_ref.c), same workload, same minute:
# REPS alternating runs of each, medians and their ratio. Usage: scripts/bench_compare.sh [N_SIDE] [REPS]
set -euo pipefail
cd "$(dirname "$0")/.."
n="${1:-46}"; reps="${2:-3}"
ref_src="${REF_SRC:-../shared/bench/sph_ref.c}"
ref_bin="${TMPDIR:-/tmp}/sph_ref"
[ -x "$ref_bin" ] || gcc -O3 -march=native -fopenmp -fno-math-errno -o "$ref_bin" "$ref_src" -lm
source scripts/mpi-env.sh
out="${TMPDIR:-/tmp}/bench_compare.$$"
: > "$out"
for _ in $(seq "$reps"); do
  OMP_NUM_THREADS=1 "$ref_bin" "$n" 5 | head -1 | sed -n 's/.* pps=\([0-9.e+]*\).*/ref \1/p' >> "$out"
  .venv/bin/sphve bench --n "$n" --steps 5 --layouts 1x1 --workloads oldroyd-b-box --json \
    | .venv/bin/python -c 'import json,sys; [print("sphve", json.loads(l)["particle_steps_per_s"]) for l in sys.stdin if "particle_steps_per_s" in l]' >> "$out"
done
.venv/bin/python - "$out" <<'PY'
import statistics, sys
rows = [ln.split() for ln in open(sys.argv[1])]
ref = [float(v) for k, v in rows if k == "ref"]
sph = [float(v) for k, v in rows if k == "sphve"]
mr, ms = statistics.median(ref), statistics.median(sph)
print(f"C reference (1 thread): {ref} -> median {mr:.3e} particle-steps/s")
print(f"sphve 1x1 oldroyd-b-box: {sph} -> median {ms:.3e} particle-steps/s")
print(f"ratio sphve / C reference = {ms / mr:.3f}")
PY
rm -f "$out"
