#!/usr/bin/env bash
# Benchmark migration on local ranks: jobs/local/migration.sh [--size small|paper] [-n RANKS] [--piece SECONDS] [CASE ...]
# (all the options of jobs/local/benchmark.sh; the cases are jobs/sweeps/migration-SIZE.txt).
exec "$(dirname "$0")/benchmark.sh" migration "$@"
