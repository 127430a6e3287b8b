"""runtime.envs.goals: a movable goal fires where an achieved point lies within its tolerance over its leading
coordinates, never on a NaN row (a step that achieved nothing)."""

from __future__ import annotations

import numpy as np

from runtime.envs.goals import HindsightGoal


def test_fires_within_the_tolerance_over_the_leading_coordinates_only():
    goal = HindsightGoal(start=0, stop=3, event=2, tolerance=0.04, dims=2)
    achieved = np.array(
        [[0.0, 0.0, 0.5], [0.03, 0.0, 0.0], [0.03, 0.03, 0.0], [np.nan, np.nan, np.nan], [0.0, 0.04, 9.0]]
    )
    np.testing.assert_array_equal(goal.fires(achieved, np.zeros(3)), [True, True, False, False, True])
    np.testing.assert_array_equal(
        goal.fires(achieved, np.array([0.03, 0.03, 0.0])), [False, True, True, False, True]
    )
