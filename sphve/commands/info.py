"""Versions, MPI, parallel HDF5 and numba threads: `sphve info`."""

import os
import sys

from ..run import logs

NAME = "info"
HELP = "versions, MPI, parallel HDF5, numba threads"


def add_arguments(p):
    """The options of `sphve info`."""


def run(args, comm):
    """Print versions, MPI vendor and size, parallel-HDF5 support and numba threads."""
    import h5py
    import mpi4py
    import numba
    import numpy
    from mpi4py import MPI

    from .. import __version__

    lib = MPI.Get_library_version().replace("\x00", "").splitlines()[0]
    log = logs.get()
    log.info(f"sphve {__version__}")
    log.info(f"python {sys.version.split()[0]}, numpy {numpy.__version__}, numba {numba.__version__}, "
             f"mpi4py {mpi4py.__version__}, h5py {h5py.__version__} (HDF5 {h5py.version.hdf5_version})")
    log.info(f"MPI: {lib}; vendor {MPI.get_vendor()}; size {comm.Get_size()}")
    log.info(f"h5py MPI (parallel HDF5): {bool(h5py.get_config().mpi)}")
    log.info(f"numba threads: {numba.get_num_threads()} (layer {numba.config.THREADING_LAYER}, "
             f"NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'unset')})")
    return 0
