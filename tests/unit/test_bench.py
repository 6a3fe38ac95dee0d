"""The bench worker reports the keys `sphve bench --json` promises, with self-consistent values."""

from sphve.run.bench import worker


def test_worker_keys_and_consistency():
    res = worker("newtonian-box", 12, 2)
    for key in ("workload", "n_particles", "ranks", "threads", "particle_steps_per_s", "s_per_step",
                "bytes_per_particle", "compile_s", "pair_evals_per_s", "phase_share"):
        assert key in res
    assert res["n_particles"] == 12**3 and res["ranks"] == 1
    n = res["n_particles"]
    assert res["particle_steps_per_s"] > 0 and res["s_per_step"] > 0
    # ~256/2 unordered pairs per particle (jittered lattice, r_cut = 4 dx) and two passes per step;
    # a pair across the periodic boundary is evaluated from both of its particles' sides (owned-ghost)
    pairs_per_step = res["pair_evals_per_s"] * res["s_per_step"]
    assert 0.8 * 256 * n < pairs_per_step < 2 * 256 * n
    assert 0 < sum(res["phase_share"].values()) <= 1.0 + 1e-9
    assert "conformation" not in res["phase_share"] and res["bytes_per_particle"] > 100
    # a periodic box runs no boundary pass at all: the phase is absent, not merely small
    assert "boundary pairs" not in res["phase_share"]
    assert 0 < res["s_per_step_median"] <= 2 * res["s_per_step"] * res["steps"]


def test_walls_add_the_boundary_pass():
    res = worker("couette-cell", 12, 1)
    assert res["phase_share"]["boundary pairs"] > 0


def test_sphere_suspension_workload_has_125_spheres_and_times_rigid_bodies():
    """The suspension workload: 125 spheres (radius >= 2 dx, clear of each other) and a rigid-body phase."""
    from sphve.run.bench import _scene

    sc = _scene("sphere-suspension", 30)
    assert len(sc.spheres) == 125 and min(s.radius for s in sc.spheres) >= 2 * sc.domain.dx - 1e-12
    res = worker("sphere-suspension", 30, 1)
    assert "rigid bodies" in res["phase_share"]
    assert res["n_particles"] < 30**3 + 125 * 40  # fluid inside the spheres was replaced, not added to
