"""The pair loops compile to SIMD code (a structural check, not a timing: performance.md explains why
the loops are written as they are; an innocent-looking edit can silently make them scalar, 2x slower).

Reference: a vectorised loop of the quintic spline holds packed square roots (vsqrtpd) in its
machine code. Compiled afresh from the Python source (cached code cannot be inspected).
"""

import platform
import re

import numpy as np
import pytest
from numba import njit

from sphve.core.model import KernelCoef, PairCoef
from sphve.core.neighbours import CellGrid
from sphve.physics import density, rates

pytestmark = pytest.mark.skipif(
    platform.machine() not in ("x86_64", "AMD64") or "avx2" not in open("/proc/cpuinfo").read(),
    reason="checks x86 AVX2 machine code")


def _table(n=400):
    rng = np.random.default_rng(0)
    x = rng.random((n, 3))
    cols = CellGrid.covering(np.zeros(3), np.ones(3), 0.25).columns(x, n)
    return cols


def _packed_sqrt(dispatcher):
    return sum(len(re.findall(r"vsqrtpd", dispatcher.inspect_asm(sig))) for sig in dispatcher.signatures)


def test_density_loop_is_vectorised():
    cols = _table()
    f = njit(fastmath=True, parallel=True)(density.number_density.py_func)  # as in density.py
    f(cols.pos, cols.table, KernelCoef(0.25, 12.0, 1.0), np.zeros((1, len(cols.xs))))
    assert _packed_sqrt(f) > 0


@pytest.mark.parametrize("polymer", [False, True])
def test_force_loop_is_vectorised(polymer):
    cols = _table()
    n = len(cols.xs)
    one = np.ones(n)
    S = np.zeros((6, n)) if polymer else None
    f = njit(fastmath=True, parallel=True)(rates.fluid_pairs.py_func)  # as in rates.py
    inp = rates.FluidInputs(one, one, one, one, one, one)
    coef = PairCoef(0.25, 12.0, -1.0, 0.1, 0.02, True, True)
    f(cols.table, cols.pos, inp, S, coef, None, np.zeros((1, 12 if polymer else 3, n)))
    assert _packed_sqrt(f) > 0
