#!/usr/bin/env bash
# Install sphve without root against a site's MPI and parallel HDF5 (environment modules, Spack, ...):
# mpi4py and h5py are built from source with pip against them, everything else comes as PyPI wheels.
#
#   module load openmpi hdf5-parallel         # whatever puts the site's mpicc on PATH
#   MPICC=mpicc HDF5_DIR=/opt/hdf5-parallel bash scripts/cluster_install.sh
#   MPICC=mpicc HDF5_PKGCONFIG_NAME=hdf5-openmpi bash scripts/cluster_install.sh   # found by pkg-config
#
# VENV (default ./.venv), PYTHON (default python3). No apt-get, no sudo. It ends by checking that mpi4py
# runs on the MPI that MPICC belongs to and that h5py has the mpio driver, and says what it found.
set -euo pipefail
cd "$(dirname "$0")/.."
: "${MPICC:?set MPICC to the site MPI compiler wrapper, e.g. MPICC=mpicc}"
command -v "$MPICC" >/dev/null || { echo "ERROR: MPICC=$MPICC is not on PATH" >&2; exit 1; }
if [ -z "${HDF5_DIR:-}" ] && [ -z "${HDF5_PKGCONFIG_NAME:-}" ]; then
  echo "ERROR: give HDF5_DIR (the parallel HDF5 install prefix) or HDF5_PKGCONFIG_NAME (its pkg-config name)" >&2
  exit 1
fi
if [ -n "${HDF5_PKGCONFIG_NAME:-}" ] && ! pkg-config --exists "$HDF5_PKGCONFIG_NAME"; then
  echo "ERROR: pkg-config does not know HDF5_PKGCONFIG_NAME=$HDF5_PKGCONFIG_NAME (PKG_CONFIG_PATH?)" >&2
  exit 1
fi
VENV="${VENV:-$PWD/.venv}"
PYTHON="${PYTHON:-python3}"
H5PY_VERSION="${H5PY_VERSION:-3.16.0}"
MPI4PY_VERSION="${MPI4PY_VERSION:-4.1.2}"
# the same pins as scripts/setup_env.sh, less mpi4py (built here)
PINS=(numpy==2.4.6 numba==0.68.1 llvmlite==0.50.0 Cython==3.3.2 pkgconfig==1.6.0 setuptools==84.2.1
      packaging==26.4 pytest==9.2.0 pytest-mpi==0.6 matplotlib==3.11.2)

[ -x "$VENV/bin/python" ] || "$PYTHON" -m venv "$VENV"
PY="$VENV/bin/python"
"$PY" -m pip install -q "${PINS[@]}"
echo "[cluster] wheels ok (${SECONDS}s)"
# mpi4py from source against MPICC (a PyPI binary wheel would carry or pick another MPI)
MPICC="$MPICC" "$PY" -m pip install -q --no-binary=mpi4py --no-cache-dir --force-reinstall --no-deps \
  "mpi4py==$MPI4PY_VERSION"
echo "[cluster] mpi4py built against $MPICC (${SECONDS}s)"
CC="$MPICC" HDF5_MPI=ON CFLAGS="${CFLAGS:--g0}" "$PY" -m pip install -q --no-binary=h5py --no-build-isolation \
  --no-cache-dir --force-reinstall --no-deps "h5py==$H5PY_VERSION"
echo "[cluster] h5py built against parallel HDF5 (${SECONDS}s)"
"$PY" -m pip install -q --no-deps --no-build-isolation -e .
"$PY" - "$MPICC" <<'PY'
import subprocess, sys
import h5py
from mpi4py import MPI
lib = MPI.Get_library_version().splitlines()[0]
wrapper = sys.argv[1]
print(f"[cluster] mpi4py {MPI.Get_version()} on: {lib}")
print(f"[cluster] h5py {h5py.__version__}, HDF5 {h5py.version.hdf5_version}, mpio driver: {h5py.get_config().mpi}")
if not h5py.get_config().mpi:
    sys.exit("ERROR: h5py was built without MPI: check HDF5_DIR / HDF5_PKGCONFIG_NAME point at a PARALLEL HDF5")
show = subprocess.run([wrapper, "-show"], capture_output=True, text=True).stdout or \
    subprocess.run([wrapper, "--showme"], capture_output=True, text=True).stdout
print(f"[cluster] {wrapper} compiles with: {show.strip()[:200]}")
PY
echo "[cluster] sphve installed in $VENV (${SECONDS}s); try: mpiexec -n 2 $VENV/bin/sphve run couette-startup --out demo-out"
