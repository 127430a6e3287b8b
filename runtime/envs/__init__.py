"""Environments the runtime ships, built from a plan's classes, task config and settings by `make_vec_env`.

Ids: "agcl/Crafting-v0" (the crafting gridworld, also registered with gymnasium). Settings read here:
`max_steps` (default 150) and `step_reward` (default −1); `recipe.<class>`, `craft_station` and
`beam_encoding` (see `runtime.envs.layout`); `goal_reward` belongs to the env × DFA product and is
accepted here unread.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym

from runtime.envs.crafting import CraftingEnv, CraftingLayout, CraftingVecEnv, EnvStep
from runtime.envs.errors import EnvironmentConfigError, UnknownEnvironment
from solver.plan import PlanClass

CRAFTING_ID = "agcl/Crafting-v0"
KNOWN_ENVIRONMENTS = (CRAFTING_ID,)
CRAFTING_SETTINGS = ("max_steps", "step_reward", "goal_reward", "craft_station", "beam_encoding")

if CRAFTING_ID not in gym.registry:
    gym.register(CRAFTING_ID, entry_point="runtime.envs.single:CraftingEnv")


def make_vec_env(
    env_id: str,
    classes: tuple[PlanClass, ...],
    config: Mapping[str, float],
    num_envs: int,
    seed: int,
    settings: Mapping[str, Any],
) -> CraftingVecEnv:
    """The vectorised env `env_id` for one task (config = its OOMDP initial state)."""
    if env_id != CRAFTING_ID:
        raise UnknownEnvironment(env_id, KNOWN_ENVIRONMENTS)
    unknown = sorted(k for k in settings if k not in CRAFTING_SETTINGS and not k.startswith("recipe."))
    if unknown:
        raise EnvironmentConfigError(
            f"{env_id} has no setting {', '.join(map(repr, unknown))} "
            f"(settings: {', '.join(CRAFTING_SETTINGS)}, recipe.<class>)"
        )
    layout = CraftingLayout.from_classes(classes, settings)
    max_steps = _number(settings, "max_steps", 150)
    if max_steps < 1 or max_steps != int(max_steps):
        raise EnvironmentConfigError(f"max_steps must be a positive integer, got {settings['max_steps']!r}")
    step_reward = _number(settings, "step_reward", -1.0)
    return CraftingVecEnv(layout, config, num_envs, seed, int(max_steps), step_reward)


def _number(settings: Mapping[str, Any], key: str, default: float) -> float:
    value = settings.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise EnvironmentConfigError(f"setting {key} must be a number, got {value!r}")
    return float(value)


__all__ = [
    "CRAFTING_ID",
    "CraftingEnv",
    "CraftingLayout",
    "CraftingVecEnv",
    "EnvStep",
    "EnvironmentConfigError",
    "UnknownEnvironment",
    "make_vec_env",
]
