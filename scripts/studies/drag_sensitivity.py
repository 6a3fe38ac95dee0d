"""What limits the fine drag levels of the default model (issue 11): phi = 0.064 at a/dx ~ 7.44 rerun with
half the Reynolds number (half the body force), half and twice the Mach number (c_s x 2, / 2), a quarter of
the background pressure P0 = c_s^2 (rho - rho0) (rho0 = 0.975 rho instead of 0.9 rho) and twice the run
length.

    NUMBA_NUM_THREADS=1 mpiexec -n 2 .venv/bin/python scripts/studies/drag_sensitivity.py \
        > docs/data/drag-sensitivity.jsonl
"""

import json
import math
import sys

from mpi4py import MPI

from sphve.validation import analytic
from sphve.validation.sphere_cases import DRAG, drag_run


def main(phi=0.064, cells=30, only=None):
    comm = MPI.COMM_WORLD
    L = (4.0 * math.pi / (3.0 * phi)) ** (1.0 / 3.0)
    G = 6.0 * math.pi * analytic.cubic_array_drag(phi) * DRAG["U"] / L**3
    c_s = DRAG["U"] / DRAG["ma"]
    variants = {"base": ([], DRAG["t_end"]),
                "Re/2": ([f"fluid.body_force=[{G / 2!r}, 0.0, 0.0]"], DRAG["t_end"]),
                "Ma/2": ([f"fluid.c_s={2 * c_s!r}"], DRAG["t_end"]),
                "2 Ma": ([f"fluid.c_s={c_s / 2!r}"], DRAG["t_end"]),
                "P0/4": (["fluid.rho0=0.975"], DRAG["t_end"]),
                "2 t_end": ([], 2 * DRAG["t_end"])}
    for name, (overrides, t_end) in variants.items():
        if only and name not in only:
            continue
        _, r = drag_run("periodic-array-drag", comm, phi, cells, overrides, t_end)
        if comm.rank == 0:
            print(json.dumps({"variant": name, **r}), flush=True)


if __name__ == "__main__":
    main(only=sys.argv[1:])
