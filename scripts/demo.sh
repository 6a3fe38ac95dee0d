#!/usr/bin/env bash
# `make demo`: the default scene (Couette start-up of Oldroyd-B) on 2 ranks, its H5MD output and a plot.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/mpi-env.sh
NP="${NP:-2}"
export NUMBA_NUM_THREADS=1
timeout 1800 mpiexec.openmpi -n "$NP" .venv/bin/sphve run couette-startup --out demo-out
.venv/bin/sphve profile demo-out/sphve.h5 --png demo-out/couette-startup-profile.png
echo "demo output: demo-out/sphve.h5 and demo-out/couette-startup-profile.png"
