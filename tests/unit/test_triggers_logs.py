"""Triggers of the run loop (simulated time, steps, wall seconds) and the rank-0 log filter."""

import logging
import time
from types import SimpleNamespace

import pytest

from sphve.run.logs import RankFilter
from sphve.run.triggers import Every


def _fire_steps(trigger, n, dt=0.1):
    sim = SimpleNamespace(t=0.0, dt=dt, step_count=0)
    fired = []
    for k in range(n + 1):
        sim.step_count, sim.t = k, k * dt
        if trigger.due(sim):
            fired.append(k)
            trigger.fired(sim)
    return fired


def test_every_simulated_time_and_steps():
    assert _fire_steps(Every(time=0.25), 10) == [0, 3, 5, 8, 10]  # t = 0, 0.3 >= 0.25, 0.5, 0.8 >= 0.75, 1.0
    assert _fire_steps(Every(steps=4), 10) == [0, 4, 8]
    assert _fire_steps(Every(steps=4, at_start=False), 10) == [4, 8]
    assert _fire_steps(Every(time=0.5, steps=3, at_start=False), 9) == [3, 5, 6, 9]


def test_every_wall_seconds():
    trig = Every(wall=0.05)
    sim = SimpleNamespace(t=0.0, dt=0.1, step_count=0)
    assert not trig.due(sim)  # the clock starts at the first question
    time.sleep(0.06)
    assert trig.due(sim)
    trig.fired(sim)
    assert not trig.due(sim)


@pytest.mark.parametrize("kwargs", [{}, {"steps": 0}, {"time": -1.0}])
def test_every_refuses_bad_cadences(kwargs):
    with pytest.raises(ValueError):
        Every(**kwargs)


def test_rank_filter_passes_rank_zero_and_marked_records():
    def record(**extra):
        r = logging.LogRecord("sphve", logging.INFO, __file__, 1, "hello", None, None)
        r.__dict__.update(extra)
        return r

    assert RankFilter(0).filter(record()) and not RankFilter(1).filter(record())
    marked = record(all_ranks=True)
    assert RankFilter(1).filter(marked) and marked.msg == "[rank 1] hello"
