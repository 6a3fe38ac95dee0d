#!/usr/bin/env bash
# Idempotent set-up of the whole sphve stack in ./.venv: Debian Open MPI + parallel HDF5 (apt, needs
# root once), PyPI wheels for numpy/numba/mpi4py/pytest/pytest-mpi/matplotlib, h5py built against
# hdf5-openmpi, then sphve itself (editable). Recipe: ../shared/stack.md (measured on this machine kind).
# Where parallel HDF5 cannot be had (no root, no system package) it says so and installs serial h5py.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${VENV:-$PWD/.venv}"
PYTHON="${PYTHON:-python3}"
H5PY_VERSION="${H5PY_VERSION:-3.16.0}"
PINS=(numpy==2.4.6 numba==0.68.1 llvmlite==0.50.0 mpi4py==4.1.2 Cython==3.3.2 pkgconfig==1.6.0
      setuptools==84.2.1 packaging==26.4)
# the optional extras of pyproject.toml, [test] and [plot], pinned here, and the linter `make lint` runs;
# MDAnalysis is the independent H5MD reader the output tests read a 2-rank file with
EXTRAS=(pytest==9.2.0 pytest-mpi==0.6 pytest-xdist==3.8.0 MDAnalysis==2.11.0 matplotlib==3.11.2 ruff==0.17.7)
APT_PKGS=(openmpi-bin libopenmpi-dev libhdf5-openmpi-dev pkgconf)
PARALLEL_HDF5=1

# 1. System packages (root once per machine).
if ! dpkg -s "${APT_PKGS[@]}" >/dev/null 2>&1; then
  if [ "$(id -u)" -eq 0 ]; then SUDO=();
  elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then SUDO=(sudo -n);
  else SUDO=(false); fi
  if "${SUDO[@]}" true 2>/dev/null; then
    "${SUDO[@]}" apt-get update -q
    "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${APT_PKGS[@]}"
  else
    echo "WARNING: cannot install ${APT_PKGS[*]} (not root, no sudo)." >&2
    echo "WARNING: without them there is no mpiexec and NO PARALLEL HDF5; h5py will be SERIAL." >&2
    PARALLEL_HDF5=0
  fi
fi
echo "[setup] system packages ok (${SECONDS}s)"

# 2. venv + binary wheels.
[ -x "$VENV/bin/python" ] || "$PYTHON" -m venv "$VENV"
PY="$VENV/bin/python"
"$PY" -m pip install -q "${PINS[@]}" "${EXTRAS[@]}"
echo "[setup] venv + wheels ok (${SECONDS}s)"

# 3. h5py against parallel HDF5, cached in a wheelhouse keyed by MPI flavour and HDF5 version.
if [ "$PARALLEL_HDF5" = 1 ] && pkg-config --exists hdf5-openmpi; then
  if ! "$PY" -c 'import h5py, sys; sys.exit(0 if h5py.get_config().mpi else 1)' 2>/dev/null; then
    KEY="h5py-$H5PY_VERSION-openmpi-hdf5-$(pkg-config --modversion hdf5-openmpi)"
    WHEELHOUSE="${WHEELHOUSE:-${XDG_CACHE_HOME:-$HOME/.cache}/mpi-stack-wheels}/$KEY"
    if ! ls "$WHEELHOUSE"/h5py-*.whl >/dev/null 2>&1; then
      CC=mpicc.openmpi HDF5_MPI=ON HDF5_PKGCONFIG_NAME=hdf5-openmpi CFLAGS="-g0" \
        "$PY" -m pip wheel -q --no-deps --no-build-isolation --no-binary=h5py --no-cache-dir \
          -w "$WHEELHOUSE" "h5py==$H5PY_VERSION"
    fi
    "$PY" -m pip install -q --no-deps --force-reinstall "$WHEELHOUSE"/h5py-*.whl
  fi
  echo "[setup] h5py (parallel) ok (${SECONDS}s)"
else
  echo "WARNING: parallel HDF5 unavailable: installing SERIAL h5py (output is gathered to rank 0)." >&2
  "$PY" -m pip install -q "h5py==$H5PY_VERSION"
fi

# 4. sphve itself, and its kernel cache warmed for every built-in scene (`sphve warm`: ~90 s on a cold
#    cache, a few seconds when it is already warm), so a first run starts stepping in seconds.
"$PY" -m pip install -q --no-deps --no-build-isolation -e ".[test,plot]"
if [ "${SPHVE_NO_WARM:-0}" != 1 ]; then
  NUMBA_NUM_THREADS=1 "$VENV/bin/sphve" warm | tail -1
  echo "[setup] kernel cache warm (${SECONDS}s)"
fi
"$PY" - <<'PY'
import h5py, mpi4py, numba, numpy
from mpi4py import MPI
print("[setup] OK: h5py", h5py.__version__, "mpi=%s" % h5py.get_config().mpi, "| mpi4py", mpi4py.__version__,
      "|", MPI.Get_library_version().splitlines()[0].split(",")[0], "| numba", numba.__version__,
      "| numpy", numpy.__version__)
PY
