"""Time-step limits: the binding limit is named; a fixed dt above the limits is refused (physics.md 7.2)."""

import pytest

from sphve.core.timestep import TimeStepError, choose_dt
from sphve.scene import load_scene

BASE = {"domain": {"size": [0.4, 0.4, 1.0], "dx": 0.05},
        "fluid": {"eta": 1.0, "c_s": 10.0, "beta": 0.5, "relaxation_time": 0.01},
        "walls": {"normal": "z"}, "time": {"t_end": 1.0}}


def test_relaxation_limit_binds_for_short_lambda():
    ts = choose_dt(load_scene(BASE))
    # 0.1 lambda = 1e-3 < sound 2 x 0.25 h / c = 3.3e-3 (h = 4 dx / 3; the default model's sound factor 2)
    assert ts.binding == "relaxation"
    assert ts.dt <= 1e-3 and ts.dt > 0.99e-3
    assert abs(ts.limits["sound"] - 2 * 0.25 * (0.2 / 3) / 10.0) < 1e-12


def test_fixed_dt_above_limit_refused_unless_forced():
    with pytest.raises(TimeStepError, match="time.dt = 0.01 exceeds the stability limit"):
        choose_dt(load_scene(BASE, ["time.dt=0.01"]))
    ts = choose_dt(load_scene(BASE, ["time.dt=0.01", "time.force_dt=true"]))
    assert ts.forced and ts.dt == 0.01
    assert choose_dt(load_scene(BASE, ["time.dt=1e-4"])).dt == 1e-4


def test_initial_acceleration_tightens_automatic_dt():
    # Reference: physics.md 7.2, dt <= 0.25 sqrt(h / max|a|). Random initial velocities of amplitude
    # 1000 in a low-viscosity box give viscous accelerations far above what the sound limit allows for.
    import numpy as np
    from mpi4py import MPI

    from sphve.core.lattice import splitmix_uniform
    from sphve.core.simulation import Simulation

    scene = load_scene({"domain": {"size": [0.4, 0.4, 0.4], "dx": 0.05},
                        "fluid": {"eta": 0.01, "c_s": 10.0}, "time": {"t_end": 1.0}})
    sim = Simulation(scene, MPI.COMM_SELF)
    assert sim.timestep.binding == "sound"
    before = sim.dt
    gid = sim.p["gid"]
    sim.p["v"][:] = 1000 * np.stack([splitmix_uniform(3 * gid + k, 1) for k in range(3)], axis=1)
    sim.initialise()
    assert sim.timestep.binding == "acceleration"
    assert sim.dt < before
    factor = sim.scene.time.acceleration_factor  # 1.25 in the default model (issue 31)
    assert sim.dt <= factor * 0.25 * (sim.coef.h / sim.max_accel) ** 0.5 * (1 + 1e-12)


def test_overshoot_of_a_fixed_dt_is_measured_not_hidden():
    """A fixed dt that does not divide the time left ends the run past t_end: `overshoot` says by how much
    (run_scene warns, and refuses when the one step is longer than all the time left); a dividing dt, an
    automatic one and a step cap end at or before t_end (None)."""
    from types import SimpleNamespace

    from sphve.core.timestep import count_steps, overshoot

    sim = SimpleNamespace(t=0.0, step_count=0, dt=1e-3)
    assert overshoot(sim, 2.5e-3, count_steps(1e-3, 2.5e-3)) == pytest.approx(5e-4)
    assert overshoot(sim, 3e-3, count_steps(1e-3, 3e-3)) is None
    assert overshoot(sim, 2.5e-3, count_steps(1e-3, 2.5e-3, max_steps=2)) is None
    sim = SimpleNamespace(t=1.0, step_count=10, dt=1e-3)  # a restart: the time left counts, not t_end
    assert overshoot(sim, 1.0001, count_steps(1e-3, 1.0001, None, 1.0, 10)) == pytest.approx(9e-4)


@pytest.mark.parametrize("key,limit", [("sound_factor", "sound"), ("viscous_factor", "viscous"),
                                       ("polymer_factor", "polymer")])
def test_a_limit_factor_scales_its_limit_only(key, limit):
    """`time.<limit>_factor` multiplies that limit of physics.md 7.2 and nothing else; at 1 every limit is the
    published constant's to the bit (the default leaves every run unchanged)."""
    from sphve.core.timestep import factor_overrides, stability_limits

    base = stability_limits(load_scene(BASE, factor_overrides(1)))
    h = 4 * 0.05 / 3
    assert base["sound"] == 0.25 * h / 10.0 and base["viscous"] == 0.125 * h * h * 1.0 / (0.5 * 1.0)
    scaled = stability_limits(load_scene(BASE, [*factor_overrides(1), f"time.{key}=2.5"]))
    for name, value in base.items():  # the factor multiplies first: equal to rounding
        assert scaled[name] == (pytest.approx(2.5 * value, rel=1e-15) if name == limit else value), name


def test_acceleration_factor_scales_the_acceleration_limit():
    """The acceleration limit 0.25 sqrt(h/max|a|) of the automatic dt (and of the guard on a fixed dt,
    `Simulation.acceleration_limit`) takes `time.acceleration_factor`."""
    from sphve.core.timestep import acceleration_limit, stability_limits

    sc = load_scene(BASE, ["fluid.body_force=[0, 0, 4.0]", "time.acceleration_factor=0.5"])
    h = 4 * 0.05 / 3
    assert stability_limits(sc)["acceleration"] == pytest.approx(0.5 * 0.25 * (h / 4.0) ** 0.5, rel=1e-15)
    assert acceleration_limit(h, 0.0, 3.0) == float("inf")


@pytest.mark.parametrize("value", ["0", "-1.5", "inf", "nan"])
def test_a_limit_factor_must_be_positive_and_finite(value):
    from sphve.scene import SceneError

    with pytest.raises(SceneError, match=r"time\.viscous_factor"):
        load_scene(BASE, [f"time.viscous_factor={value}"])


def test_the_models_factors():
    """The default model takes the sound limit at 2 x Morris's constant and the viscous and polymer limits at
    1.25 x (issue 31's measured choice, docs/accuracy.md), "paper" and "morris" at Morris's own (1); a factor
    the scene gives wins over its model's; a factor that is not finite and > 0 is refused, naming the key."""
    from sphve.core.timestep import stability_limits
    from sphve.scene.schema import SceneError

    paper = stability_limits(load_scene(BASE, ["model=paper"]))
    sphve = stability_limits(load_scene(BASE))
    for name, f in (("sound", 2.0), ("viscous", 1.25), ("polymer", 1.25)):
        assert sphve[name] == pytest.approx(f * paper[name], rel=1e-15), name
    assert sphve["relaxation"] == paper["relaxation"]  # 0.1 lambda: not a Morris limit, not scaled
    assert stability_limits(load_scene(BASE, ["model=morris"]))["viscous"] == paper["viscous"]
    own = load_scene(BASE, ["time.viscous_factor=1.2"]).time
    assert (own.viscous_factor, own.sound_factor, own.acceleration_factor) == (1.2, 2.0, 1.25)
    for bad in ("0", "-1", "inf"):
        with pytest.raises(SceneError, match="time.viscous_factor"):
            load_scene(BASE, [f"time.viscous_factor={bad}"])
