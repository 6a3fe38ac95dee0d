#!/usr/bin/env bash
# Benchmark sedimentation on local ranks: jobs/local/sedimentation.sh [--size small|paper] [-n RANKS] [--piece SECONDS] [CASE ...]
# (all the options of jobs/local/benchmark.sh; the cases are jobs/sweeps/sedimentation-SIZE.txt).
exec "$(dirname "$0")/benchmark.sh" sedimentation "$@"
