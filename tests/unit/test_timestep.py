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
