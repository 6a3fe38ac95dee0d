#!/usr/bin/env bash
# Benchmark rotation on local ranks: jobs/local/rotation.sh [--size small|paper] [-n RANKS] [--piece SECONDS] [CASE ...]
# (all the options of jobs/local/benchmark.sh; the cases are jobs/sweeps/rotation-SIZE.txt).
exec "$(dirname "$0")/benchmark.sh" rotation "$@"
