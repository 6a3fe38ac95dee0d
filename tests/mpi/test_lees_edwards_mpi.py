"""Lees-Edwards shear on 1 rank and on all ranks of COMM_WORLD agrees particle by particle after 200 steps.

Reference: the same run on one rank (issue 18: 1e-10). The grids split the gradient direction z (the shear
boundary lies between ranks) or the vorticity direction y; the flow direction x stays whole.
"""

import numpy as np
import pytest
from mpi4py import MPI

from sphve.core.simulation import Simulation
from sphve.scene import load_scene

STEPS = 200


def _run(scene, comm):
    sim = Simulation(scene, comm)
    for _ in range(STEPS):
        sim.step()
    return sim


def _periodic_rel(a, b, length):
    """Largest difference of positions, each component taken modulo the box length, over the box size."""
    d = np.abs(a - b)
    d = np.minimum(d, length - d)
    return float(np.max(d) / np.max(length))


@pytest.mark.mpi(min_size=2)
@pytest.mark.parametrize("dims", [[1, 1, 0], [1, 0, 1]])
def test_one_vs_n_ranks_with_lees_edwards(dims, gather):
    over = ["domain.size=[0.4, 0.4, 0.4]", "shear.rate=2.0", f"domain.dims={dims}"]
    par_sim = _run(load_scene("bulk-shear-oldroyd-b", over), MPI.COMM_WORLD)
    assert par_sim.decomp.dims[0] == 1 and max(par_sim.decomp.dims) == MPI.COMM_WORLD.size
    par = gather(par_sim, ["x", "v", "c"])
    ser = gather(_run(load_scene("bulk-shear-oldroyd-b", over[:2]), MPI.COMM_SELF), ["x", "v", "c"])
    assert np.array_equal(par["gid"], ser["gid"])
    length = par_sim.decomp.length
    errs = {"x": _periodic_rel(par["x"], ser["x"], length)}
    for k in ("v", "c"):
        errs[k] = float(np.max(np.abs(par[k] - ser[k])) / np.max(np.abs(ser[k])))
    if MPI.COMM_WORLD.rank == 0:
        print(f"\nLees-Edwards dims {par_sim.decomp.dims}: 1 vs {MPI.COMM_WORLD.size} ranks after {STEPS} "
              f"steps, max relative differences {errs}")
    assert max(errs.values()) <= 1e-10, errs
    # the shear has acted: the conformation left c = I and the flow kept its profile's extremes
    assert np.abs(par["c"] - [1, 0, 0, 1, 0, 1]).max() > 1e-3
    assert np.abs(par["v"][:, 0]).max() > 0.3


#: A small suspension: random spheres plus one straddling the shear boundary z = 0 and moving down through
#: it, so centre wraps, sheared images of boundary particles, image velocities and lubrication across it
#: all take part.
SUSPENSION = ["domain.size=[0.4, 0.4, 0.4]", "shear.rate=2.0", "suspension.phi=0.08",
              "spheres=[{centre=[0.2, 0.1, 0.001], radius=0.0625, velocity=[0.0, 0.0, -0.5]}]"]


@pytest.mark.mpi(min_size=2)
def test_one_vs_n_ranks_with_spheres_across_the_shear_boundary(gather):
    over = SUSPENSION + ["domain.dims=[1, 1, 0]"]
    par_sim = _run(load_scene("suspension-rheology", over), MPI.COMM_WORLD)
    ser_sim = _run(load_scene("suspension-rheology", SUSPENSION), MPI.COMM_SELF)
    par, ser = gather(par_sim, ["x", "v", "c"]), gather(ser_sim, ["x", "v", "c"])
    assert np.array_equal(par["gid"], ser["gid"])
    length = par_sim.decomp.length
    errs = {"x": _periodic_rel(par["x"], ser["x"], length)}
    for k in ("v", "c"):
        errs[k] = float(np.max(np.abs(par[k] - ser[k])) / np.max(np.abs(ser[k])))
    ps, ss = par_sim.spheres, ser_sim.spheres
    errs["centre"] = _periodic_rel(ps.centre, ss.centre, length)
    for k in ("velocity", "omega"):
        errs[k] = float(np.max(np.abs(getattr(ps, k) - getattr(ss, k))) / np.max(np.abs(getattr(ss, k))))
    sp, st = par_sim.stress()["total"], ser_sim.stress()["total"]
    errs["stress"] = float(np.max(np.abs(sp - st)) / np.max(np.abs(st)))
    if MPI.COMM_WORLD.rank == 0:
        print(f"\nsuspension under Lees-Edwards, dims {par_sim.decomp.dims}: 1 vs {MPI.COMM_WORLD.size} "
              f"ranks after {STEPS} steps, max relative differences {errs}")
    assert max(errs.values()) <= 1e-10, errs
    # the straddling sphere crossed the shear boundary downwards: wrapped to the top, where its x velocity
    # rose by the jump rate L_z = 0.8 from the bottom's affine -0.4 to about the top's +0.4
    assert ps.centre[0, 2] > 0.3 and ps.velocity[0, 0] > 0.2, (ps.centre[0], ps.velocity[0])


@pytest.mark.mpi(min_size=2)
def test_a_rheometer_point_in_pieces_on_all_ranks(tmp_path_factory):
    """`sphve rheology --state` on all ranks: the piece's stop is decided together (rank 0's clock, summed
    over the ranks), every rank returns 75, and the same command continues to the same row as a run in one
    go on the same ranks (reference: that run; the continuation is bit-identical on the same layout)."""
    import json

    from sphve import cli

    comm = MPI.COMM_WORLD
    root = comm.bcast(str(tmp_path_factory.mktemp("pieces")) if comm.rank == 0 else None)
    argv = ["rheology", "--phi", "0.1", "--wi", "0", "--a-dx", "2", "--box", "5", "--strain", "0.02,0.02"]
    whole, parts = f"{root}/whole.jsonl", f"{root}/parts.jsonl"
    assert cli.main(argv + ["--out", whole]) == 0
    state = ["--out", parts, "--state", f"{root}/state"]
    assert cli.main(argv + state + ["--piece", "0"]) == 75
    assert cli.main(argv + state) == 0
    if comm.rank == 0:
        rows = [[json.loads(ln) for ln in open(p)] for p in (whole, parts)]
        for a, b in zip(*rows, strict=True):
            assert b.get("pieces", 1) >= 1 and a["parts"] == b["parts"] and a["steps"] == b["steps"]
        assert rows[1][0]["pieces"] == 2
