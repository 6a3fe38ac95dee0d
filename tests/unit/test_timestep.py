"""Time-step limits: the binding limit is named; a fixed dt above the limits is refused (physics.md 7.2)."""

import pytest

from sphve.scene import load_scene
from sphve.timestep import TimeStepError, choose_dt

BASE = {"domain": {"size": [0.4, 0.4, 1.0], "dx": 0.05},
        "fluid": {"eta": 1.0, "c_s": 10.0, "beta": 0.5, "relaxation_time": 0.01},
        "walls": {"normal": "z"}, "time": {"t_end": 1.0}}


def test_relaxation_limit_binds_for_short_lambda():
    ts = choose_dt(load_scene(BASE))
    # 0.1 lambda = 1e-3 < sound 0.25 h / c = 1.667e-3 (h = 4 dx / 3)
    assert ts.binding == "relaxation"
    assert ts.dt <= 1e-3 and ts.dt > 0.99e-3
    assert abs(ts.limits["sound"] - 0.25 * (0.2 / 3) / 10.0) < 1e-12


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

    from sphve.lattice import splitmix_uniform
    from sphve.simulation import Simulation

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
    assert sim.dt <= 0.25 * (sim.coef.h / sim.max_accel) ** 0.5 * (1 + 1e-12)
