"""The linear model's backends under a time limit: a passed deadline stops the solve, a generous one leaves
the answer unchanged."""

from __future__ import annotations

import time

import pytest

from solver.milp import BACKENDS, LinearModel, TimeLimitReached, solve, time_limit


def _knapsack() -> LinearModel:
    m = LinearModel()
    xs = [m.binary() for _ in range(6)]
    m.add({x: w for x, w in zip(xs, (3, 4, 5, 6, 7, 8), strict=True)}, hi=15)
    m.objective = {x: -v for x, v in zip(xs, (4, 5, 7, 8, 9, 11), strict=True)}
    return m


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_generous_limit_gives_the_same_optimum(backend):
    free = solve(_knapsack(), backend)
    with time_limit(60.0):
        limited = solve(_knapsack(), backend)
    assert free.status == limited.status == "optimal"
    assert limited.objective == pytest.approx(free.objective) == pytest.approx(-20.0)


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_solve_after_the_deadline_is_refused_with_the_limit_named(backend):
    with time_limit(0.01):
        time.sleep(0.02)
        with pytest.raises(TimeLimitReached, match="time limit of 0.01 s") as stop:
            solve(_knapsack(), backend)
    assert "--time-limit" in stop.value.hint
    assert solve(_knapsack(), backend).status == "optimal"  # the limit ends with its block
