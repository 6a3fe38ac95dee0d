#!/usr/bin/env bash
# `make demo`: the default scene (Couette start-up of Oldroyd-B) on 2 ranks, its parallel H5MD output with
# the XDMF sidecar, the per-body file and the checkpoint, then plots: the velocity profile against the
# analytic solution (`sphve profile`) and a Tr(c) slice with the per-body CSV (`sphve post`).
# --overwrite: the demo can be run again into the same folder.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/mpi-env.sh
NP="${NP:-2}"
export NUMBA_NUM_THREADS=1
timeout 1800 mpiexec.openmpi -n "$NP" .venv/bin/sphve run couette-startup --out demo-out --overwrite
.venv/bin/sphve profile demo-out/sphve.h5 --png demo-out/couette-startup-profile.png
.venv/bin/sphve post demo-out/sphve.h5
echo "demo output in demo-out/: sphve.h5 (+ sphve.frames/, sphve.xmf for ParaView), bodies.h5, checkpoint.h5,"
echo "  couette-startup-profile.png, sphve-slice.png, sphve-bodies.csv"
