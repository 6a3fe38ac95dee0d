"""Phase timers are exclusive: nested phases are not counted twice (the bench's shares add up)."""

import time

from sphve.core.timers import PhaseTimers


def test_nested_phases_are_exclusive():
    t = PhaseTimers()
    t0 = time.perf_counter()
    with t("forces"):
        time.sleep(0.02)
        with t("neighbour search"):
            time.sleep(0.03)
        with t("boundary pairs"):
            time.sleep(0.01)
    wall = time.perf_counter() - t0
    assert t.total["neighbour search"] >= 0.03
    assert t.total["boundary pairs"] >= 0.01
    assert 0.02 <= t.total["forces"] < 0.02 + 0.03  # the 0.04 s of nested phases taken off
    assert abs(sum(t.total.values()) - wall) < 1e-3
