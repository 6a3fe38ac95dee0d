"""Quick forms of the `sphve validate` cases that run in the default suite (full forms are `slow`).

References: Waters & King start-up Couette series (physics.md 8.2) and homogeneous-shear start-up of
Oldroyd-B (8.3). Tolerances are the cases' own (2% of V; 1% relative on c), checked at the same
resolution as the full cases over the early sample times only (couette-startup includes the overshoot
at t ~ 0.28).
"""

import pytest
from mpi4py import MPI

from sphve.validation.cases import run_case


@pytest.mark.parametrize("case", ["couette-startup", "couette-steady"])
def test_quick_case_passes(case):
    res = run_case(case, MPI.COMM_SELF, quick=True)
    print(res)
    assert res["error"] <= res["tolerance"], res
    assert res["passed"]
    assert res["steps"] > 100 and res["n_particles"] > 1000


@pytest.mark.slow
@pytest.mark.parametrize("case", ["couette-startup", "couette-steady", "poiseuille-startup",
                                  "poiseuille-newtonian"])
def test_full_case_passes(case):
    res = run_case(case, MPI.COMM_WORLD, quick=False)
    assert res["passed"], res
