"""The rewards' bound (`agcl_dsl.rewards`): max(1, |reward_scale|) × (max_steps × |step_reward| +
|goal_reward|) at most 1e18, with the setting to blame; the .agcl checks and plan.json's report it
(tests/agcl_dsl/test_golden_diagnostics.py, tests/runtime/test_hostile_plans.py)."""

from __future__ import annotations

import pytest

from agcl_dsl.environments import ENVIRONMENTS
from agcl_dsl.rewards import FLOAT32_MAX, REWARD_LIMIT, reward_excess

GRID = "agcl/Crafting-v0"
DEFAULTS = {"max_steps": 150, "step_reward": -1, "goal_reward": 1000}


def test_the_defaults_and_the_bound_itself_pass():
    for env_id in ENVIRONMENTS:
        assert reward_excess(env_id, {}, {}) is None
    assert reward_excess(GRID, DEFAULTS, {"reward_scale": 0.01}) is None
    at_limit = {"max_steps": 10**6, "step_reward": -(REWARD_LIMIT - 1e12) / 10**6, "goal_reward": 1e12}
    assert reward_excess(GRID, at_limit, {}) is None
    assert REWARD_LIMIT * 1e20 < FLOAT32_MAX  # the room left for the learner's sums


@pytest.mark.parametrize(
    ("settings", "options", "key"),
    [
        ({"goal_reward": 1e308}, {}, "goal_reward"),
        ({"goal_reward": 3.5e38}, {}, "goal_reward"),  # beyond float32, not float64
        ({"goal_reward": -2e18}, {}, "goal_reward"),
        ({"step_reward": -1e308}, {}, "step_reward"),  # 150 × 1e308 is inf in float64
        ({"step_reward": -1e17}, {}, "step_reward"),  # within float32 alone, not summed over 150 steps
        ({"max_steps": 10**19}, {}, "max_steps"),
        ({"max_steps": 10**400, "step_reward": -1}, {}, "max_steps"),  # more digits than a float holds
        ({"goal_reward": 1e16}, {"reward_scale": 1e3}, "reward_scale"),  # fits unscaled, not scaled
    ],
)
def test_over_the_bound_names_the_setting_to_blame(settings, options, key):
    excess = reward_excess(GRID, {**DEFAULTS, **settings}, options)
    assert excess is not None and excess.key == key
    assert excess.message.startswith(f"{key} = ") and "1e+18" in excess.message
    assert "max(1, reward_scale)" in excess.hint


def test_values_that_are_not_numbers_are_left_to_their_own_checks():
    assert reward_excess(GRID, {"goal_reward": "1e308"}, {}) is None
    assert reward_excess(GRID, {"goal_reward": True}, {}) is None
    assert reward_excess(GRID, {"goal_reward": 1e17}, {"reward_scale": "fast"}) is None
    assert reward_excess("other/Env-v0", {"goal_reward": 1e308}, {}) is None  # passed through unchecked
    assert reward_excess(GRID, {"max_steps": 10**400, "step_reward": 0}, {}) is None  # no inf × 0


def test_a_small_reward_scale_does_not_shrink_the_products_float32_rewards():
    assert reward_excess(GRID, {"goal_reward": 1e19}, {"reward_scale": 1e-3}) is not None
