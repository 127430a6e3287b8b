"""The plateau rule on scripted learning curves: fires on flat ones, not on rising ones, not too early."""

from __future__ import annotations

import numpy as np
import pytest

from runtime.stopping import PlateauRule, plateaued, stop_reason

RULE = PlateauRule(window=5, min_delta=0.05, min_interactions=1_000)
LATE = 10_000  # interactions well past the rule's minimum


def test_a_flat_curve_plateaus():
    assert plateaued([0.2] * 12, LATE, RULE)
    assert plateaued([0.0] * 6, LATE, RULE)  # window + 1 points are enough


def test_a_wobbling_flat_curve_plateaus():
    noise = np.random.default_rng(0).uniform(-0.1, 0.1, size=40)
    curve = list(0.3 + noise)
    assert plateaued(curve, LATE, RULE)


def test_a_rising_curve_does_not_plateau():
    rising = [0.02 * i for i in range(30)]  # +0.1 per window of 5 points
    assert not any(plateaued(rising[:t], LATE, RULE) for t in range(1, len(rising) + 1))


def test_a_curve_that_rose_within_the_window_does_not_plateau():
    curve = [0.1] * 20 + [0.1, 0.1, 0.1, 0.1, 0.2]
    assert not plateaued(curve, LATE, RULE)
    assert plateaued(curve + [0.2] * 5, LATE, RULE)  # and then stays flat for a whole window


def test_a_fall_below_the_earlier_best_counts_as_no_progress():
    assert plateaued([0.4] * 10 + [0.1] * 5, LATE, RULE)


def test_not_before_the_minimum_interactions_or_a_full_window():
    flat = [0.0] * 12
    assert not plateaued(flat, RULE.min_interactions - 1, RULE)
    assert plateaued(flat, RULE.min_interactions, RULE)
    assert not plateaued([0.0] * RULE.window, LATE, RULE)


def test_a_curve_still_on_the_floor_has_not_plateaued_under_a_success_floor():
    floor = PlateauRule(window=5, min_delta=0.05, min_interactions=1_000, min_success=0.1)
    assert plateaued([0.0] * 40, LATE, RULE)  # without a floor, a flat zero curve stops
    assert not plateaued([0.0] * 40, LATE, floor)  # with one, it has not begun to learn
    assert not plateaued([0.0] * 30 + [0.05] * 10, LATE, floor)  # below the floor still
    assert plateaued([0.0] * 30 + [0.1] * 10, LATE, floor)  # left the floor, then flat: a plateau
    assert plateaued([0.0] * 20 + [0.3] + [0.0] * 19, LATE, floor)  # it rose once: the best counts
    rising = [0.02 * i for i in range(30)]
    assert not any(plateaued(rising[:t], LATE, floor) for t in range(1, len(rising) + 1))


def test_the_smallest_gain_that_counts_as_progress():
    base = [0.3] * 10
    assert not plateaued(base + [0.36] + [0.3] * 4, LATE, RULE)
    assert plateaued(base + [0.34] + [0.3] * 4, LATE, RULE)


def test_stop_reasons():
    assert stop_reason(True, False) == "threshold"
    assert stop_reason(True, True) == "threshold"
    assert stop_reason(False, True) == "plateau"
    assert stop_reason(False, False) == "budget"


def test_a_rule_needs_a_window():
    with pytest.raises(ValueError, match="plateau_window"):
        PlateauRule(window=0, min_delta=0.05, min_interactions=0)
