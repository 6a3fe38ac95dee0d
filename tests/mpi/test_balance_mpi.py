"""Dynamic load balance (issue 17): a rank that starts with twice the particles is evened out by moving the
slab edges, and the run still agrees with the 1-rank run; a checkpoint keeps the moved edges."""

import os

import numpy as np
import pytest
from mpi4py import MPI

from decomposition import imbalance
from sphve.core.simulation import Simulation
from sphve.io.checkpoint import write_checkpoint
from sphve.scene import load_scene, scene_to_dict

# An Oldroyd-B Couette flow with a sphere (fluid, wall and sphere particles all cross the moving edges);
# the slab is cut along z, the longest direction with walls at its ends.
SCENE = {"domain": {"size": [0.75, 0.75, 1.5], "dx": 1 / 12, "jitter": 0.1, "layout": "slab"},
         "fluid": {"eta": 1.0, "beta": 0.7, "relaxation_time": 0.2, "c_s": 10.0},
         "walls": {"normal": "z", "velocity_low": [-1, 0, 0], "velocity_high": [1, 0, 0]},
         "spheres": [{"centre": [0.375, 0.375, 0.7], "radius": 0.2}],
         "time": {"t_end": 1.0}}


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def _skew(sim):
    """Edges that give rank 0 (the low end) a slab twice as thick as each other rank's, so about twice
    their particles (2/3 against 1/3 on 2 ranks: max/mean ~4/3)."""
    d = sim.decomp
    z = d.lo[2] + d.length[2] * np.concatenate([[0.0], (np.arange(1, d.size + 1) + 1) / (d.size + 1)])
    sim.set_edges([d.edges[0], d.edges[1], z])
    counts = _counts(sim)
    assert counts[0] > 1.8 * counts[1:].max(), counts


def _counts(sim):
    return sim.decomp.loads(np.ones(sim.n_owned))


@pytest.mark.mpi(min_size=2)
def test_balance_evens_out_twice_the_particles_and_matches_one_rank(gather):
    """Reference: the same 60 steps on one rank (no edges to move). Started with rank 0 holding ~2x the
    others, count balancing every 10 steps (relax 0.5: half way each time) brings max/mean below 1.05,
    and positions, velocities and conformations agree with the 1-rank run to 1e-10 relative (the
    1-vs-N-ranks bound of test_equivalence: only the order of floating-point sums differs)."""
    world = MPI.COMM_WORLD
    sc = load_scene(SCENE)
    par = Simulation(sc, world)
    _skew(par)
    start = imbalance(_counts(par))
    moved = 0
    for step in range(60):
        if step and step % 10 == 0:
            moved += par.rebalance("count", relax=0.5, threshold=1.05)[1]
        par.step()
    end = imbalance(_counts(par))
    ser = Simulation(sc, MPI.COMM_SELF)
    for _ in range(60):
        ser.step()
    a, b = gather(par, ["x", "v", "c"]), gather(ser, ["x", "v", "c"])
    assert np.array_equal(a["gid"], b["gid"])
    errs = {k: _rel(a[k], b[k]) for k in ("x", "v", "c")}
    sphere = _rel(par.spheres.velocity, ser.spheres.velocity)
    if world.rank == 0:
        print(f"\nbalance: max/mean particles {start:.3f} -> {end:.3f} after {moved} moves; 1 vs "
              f"{world.size} ranks: {errs}, sphere velocity {sphere:.2e}")
    assert moved >= 2 and end < 1.05
    assert max(errs.values()) <= 1e-10 and sphere <= 1e-10, (errs, sphere)


@pytest.mark.mpi(min_size=2)
def test_checkpoint_keeps_the_balanced_edges(tmp_path_factory, gather):
    """A checkpoint written after the edges moved restores them on the same rank count, so the continued
    run is bit-identical to the uninterrupted one (10 more steps)."""
    world = MPI.COMM_WORLD
    sc = load_scene(SCENE)
    sim = Simulation(sc, world)
    _skew(sim)
    for _ in range(5):
        sim.step()
    assert sim.rebalance("count", relax=1.0, threshold=1.05)[1]
    path = world.bcast(str(tmp_path_factory.mktemp("balance") / "checkpoint.h5") if world.rank == 0 else None)
    write_checkpoint(sim, path, "test", scene_to_dict(sc))
    back = Simulation.from_checkpoint(path, sc, world)
    assert all(np.array_equal(e, f) for e, f in zip(back.decomp.edges, sim.decomp.edges, strict=True))
    assert back.n_owned == sim.n_owned
    for _ in range(10):
        sim.step()
        back.step()
    a, b = gather(sim, ["x", "v", "c"]), gather(back, ["x", "v", "c"])
    for k in ("x", "v", "c"):
        assert np.array_equal(a[k], b[k]), k
    if world.rank == 0:
        os.remove(path)


@pytest.mark.mpi(min_size=2)
def test_run_scene_balances_by_time_when_the_scene_asks(tmp_path_factory, gather):
    """`balance.every` wires the balance into `sphve run`: by measured time with threshold 1 the edges move
    (step times are never exactly equal), and 20 steps still agree with a 1-rank run of the same scene to
    1e-10 relative (reference: the 1-rank `run_scene`, on rank 0)."""
    from sphve.run.runner import run_scene

    world = MPI.COMM_WORLD
    over = {"balance": {"every": 5, "by": "time", "threshold": 1.0, "relax": 0.5},
            "output": {"every": 10.0, "bodies_every": 0, "log_every": 1000}}
    sc = load_scene({**SCENE, **over})
    root = world.bcast(str(tmp_path_factory.mktemp("balance-run")) if world.rank == 0 else None)
    par, _, _ = run_scene(sc, world, os.path.join(root, "par"), max_steps=20, log=False)
    even = np.linspace(par.decomp.lo[2], par.decomp.hi[2], world.size + 1)
    assert not np.allclose(par.decomp.edges[2], even, rtol=0, atol=1e-9), par.decomp.edges[2]
    a = gather(par, ["x", "v", "c"])
    if world.rank == 0:
        ser, _, _ = run_scene(sc, MPI.COMM_SELF, os.path.join(root, "ser"), max_steps=20, log=False)
        b = gather(ser, ["x", "v", "c"])
        assert ser.step_count == par.step_count == 20
        errs = {k: _rel(a[k], b[k]) for k in ("x", "v", "c")}
        assert max(errs.values()) <= 1e-10, errs
