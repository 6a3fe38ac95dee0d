"""The isolated-blob angular momentum check (tests/unit/test_angular_momentum.py) on all ranks and on one:
both conserve it to 1e-12 relative (round-off; issue 11)."""

import pytest
from mpi4py import MPI

from sphve.validation.angular import blob_simulation, torque_residual


@pytest.mark.mpi(min_size=2)
@pytest.mark.parametrize("model", ["sphve", "paper"])
def test_angular_momentum_on_one_and_n_ranks(model):
    out = {}
    for name, comm in (("world", MPI.COMM_WORLD), ("self", MPI.COMM_SELF)):
        sim = blob_simulation(comm, model)
        sim.evaluate_rates()
        out[name] = torque_residual(sim)
    if MPI.COMM_WORLD.rank == 0:
        print(f"\n{model}: {MPI.COMM_WORLD.size} ranks {out['world']}, 1 rank {out['self']}")
    assert out["world"][0] <= 1e-12 and out["self"][0] <= 1e-12
    # the same blob on every rank count: the scales agree (summation order aside)
    assert out["world"][1] == pytest.approx(out["self"][1], rel=1e-10)
