#!/usr/bin/env bash
# Benchmark pair on local ranks: jobs/local/pair.sh [--size small|paper] [-n RANKS] [--piece SECONDS] [CASE ...]
# (all the options of jobs/local/benchmark.sh; the cases are jobs/sweeps/pair-SIZE.txt).
exec "$(dirname "$0")/benchmark.sh" pair "$@"
