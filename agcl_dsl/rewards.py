"""The bound on an environment's rewards: what the learner's float32 arithmetic can hold, with room to spare.

The env × DFA product casts every step's reward (`step_reward`, plus `goal_reward` on success) to float32,
and the learner multiplies it by the DQN option `reward_scale` and learns float32 values that sum them over
episodes. A reward beyond float32's range (about 3.4e38) becomes infinite, and a return that large leaves no
room for those sums: training would fail part-way, checkpoints written, instead of refusing the input.

The bound: an episode ends at the goal or after `max_steps` steps, so its return is at most
B = max_steps × |step_reward| + |goal_reward| in magnitude, and the learner sees it times `reward_scale`.
A plan or task is refused unless

    max(1, |reward_scale|) × (max_steps × |step_reward| + |goal_reward|) ≤ REWARD_LIMIT = 1e18,

the factor max(1, ·) covering both the product's unscaled float32 rewards and the learner's scaled ones.
It leaves a factor of 3.4e20 below float32's largest value for the discounted sums the learner bootstraps
(1/(1 − γ): 50 at γ = 0.98) and the TD errors formed from them; real tasks are far below it (the defaults
give 1,150 on the gridworld). Settings that are not numbers are left to the environment's own checks, the
option to the learner's, and an unknown environment id's settings pass unchecked.

`reward_excess` is the one statement of the bound; `agcl_dsl.plan.integrity` (plan.json, E203 at the JSON
path) and `agcl_dsl.checks.environment` (a .agcl file, E027 at the setting) report what it finds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from agcl_dsl.environments import ENVIRONMENTS
from agcl_dsl.learners import LEARNERS

REWARD_LIMIT = 1e18
FLOAT32_MAX = 3.4028234663852886e38
REWARD_KEYS = ("max_steps", "step_reward", "goal_reward")  # the environment settings the bound reads
SCALE_OPTION = "reward_scale"  # the learner option it reads
_DEFAULT_SCALE = float(LEARNERS["dqn"].defaults[SCALE_OPTION])  # type: ignore[arg-type]


@dataclass(frozen=True, slots=True)
class RewardExcess:
    """Rewards over the bound: the setting to blame (`key`, one of REWARD_KEYS or SCALE_OPTION), why, and
    what to do."""

    key: str
    message: str
    hint: str


def reward_excess(
    env_id: str, settings: Mapping[str, object], options: Mapping[str, object]
) -> RewardExcess | None:
    """The excess of environment `env_id` with `settings` under the learner `options`, or None when the
    rewards are within the bound (see the module docstring) or cannot be judged here."""
    entry = ENVIRONMENTS.get(env_id)
    if entry is None:
        return None
    steps = _magnitude(settings.get("max_steps", entry.max_steps))
    step = _magnitude(settings.get("step_reward", entry.step_reward))
    goal = _magnitude(settings.get("goal_reward", entry.goal_reward))
    scale = _magnitude(options.get(SCALE_OPTION, _DEFAULT_SCALE))
    if steps is None or step is None or goal is None or scale is None:
        return None
    per_steps = steps * step if steps and step else 0.0  # no inf × 0
    episode = per_steps + goal
    factor = max(1.0, scale)
    if episode * factor <= REWARD_LIMIT:
        return None
    sum_text = f"max_steps × |step_reward| + |goal_reward| = {steps:g} × {step:g} + {goal:g} = {episode:g}"
    if episode <= REWARD_LIMIT:
        key = SCALE_OPTION
        message = (
            f"reward_scale = {scale:g} is too large for these rewards: the learner sees an episode's return, "
            f"up to {sum_text}, times {scale:g}: {episode * factor:g}, over the bound of {REWARD_LIMIT:g}"
        )
    else:
        key = "goal_reward" if goal >= per_steps else "max_steps" if steps > step else "step_reward"
        message = (
            f"{key} = {_written(settings, key)} makes an episode's return too large for the learner's "
            f"float32 values: {sum_text}, over the bound of {REWARD_LIMIT:g}"
        )
    hint = (
        f"keep max(1, reward_scale) × (max_steps × |step_reward| + |goal_reward|) ≤ {REWARD_LIMIT:g} "
        f"(float32 holds up to {FLOAT32_MAX:.3g}; the rest is room for the learner's discounted sums); "
        f"{entry.id} defaults to {entry.max_steps} steps, {entry.step_reward:g} per step and "
        f"{entry.goal_reward:g} for the goal"
    )
    return RewardExcess(key, message, hint)


def _magnitude(value: object) -> float | None:
    """|value| as a float (infinite when too large for one), None when it is not a number."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    try:
        return abs(float(value))
    except OverflowError:  # an integer of more digits than a float holds
        return math.inf


def _written(settings: Mapping[str, object], key: str) -> str:
    """The setting as written, shortened when it is a long integer."""
    value = settings.get(key)
    text = f"{value:g}" if isinstance(value, float) else str(value)
    return text if len(text) <= 20 else f"{text[:8]}…({len(text)} digits)"
