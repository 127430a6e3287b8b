"""Environments the runtime ships, built from a plan's classes, task config and settings by `make_vec_env`.

Ids (each also registered with gymnasium): "agcl/Crafting-v0" (the crafting gridworld) and
"agcl/Turtlebot-v0" (the same task in a continuous world, `runtime.envs.turtlebot`). Settings read here:
`max_steps` (default 150 on the grid, 300 for the Turtlebot) and `step_reward` (default −1);
`recipe.<class>`, `craft_station` and `beam_encoding` (see `runtime.envs.layout`); `goal_reward` belongs to
the env × DFA product and is accepted here unread.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym

from runtime.envs.crafting import CraftingEnv, CraftingLayout, CraftingVecEnv, EnvStep
from runtime.envs.errors import EnvironmentConfigError, UnknownEnvironment
from runtime.envs.turtlebot import TurtlebotEnv, TurtlebotVecEnv
from solver.plan import PlanClass

CRAFTING_ID = "agcl/Crafting-v0"
TURTLEBOT_ID = "agcl/Turtlebot-v0"
VECTOR_ENVS: dict[str, tuple[type[CraftingVecEnv] | type[TurtlebotVecEnv], int]] = {
    CRAFTING_ID: (CraftingVecEnv, 150),  # the class and its default max_steps
    TURTLEBOT_ID: (TurtlebotVecEnv, 300),
}
KNOWN_ENVIRONMENTS = tuple(VECTOR_ENVS)
ENV_SETTINGS = ("max_steps", "step_reward", "goal_reward", "craft_station", "beam_encoding")

GYM_ENTRY_POINTS = {
    CRAFTING_ID: "runtime.envs.single:CraftingEnv",
    TURTLEBOT_ID: "runtime.envs.turtlebot:TurtlebotEnv",
}


def _register_with_gymnasium() -> None:
    for env_id, entry_point in GYM_ENTRY_POINTS.items():
        if env_id not in gym.registry:
            gym.register(env_id, entry_point=entry_point)


_register_with_gymnasium()


def make_vec_env(
    env_id: str,
    classes: tuple[PlanClass, ...],
    config: Mapping[str, float],
    num_envs: int,
    seed: int,
    settings: Mapping[str, Any],
) -> CraftingVecEnv | TurtlebotVecEnv:
    """The vectorised env `env_id` for one task (config = its OOMDP initial state)."""
    if env_id not in VECTOR_ENVS:
        raise UnknownEnvironment(env_id, KNOWN_ENVIRONMENTS)
    env_class, default_steps = VECTOR_ENVS[env_id]
    unknown = sorted(k for k in settings if k not in ENV_SETTINGS and not k.startswith("recipe."))
    if unknown:
        raise EnvironmentConfigError(
            f"{env_id} has no setting {', '.join(map(repr, unknown))} "
            f"(settings: {', '.join(ENV_SETTINGS)}, recipe.<class>)"
        )
    layout = CraftingLayout.from_classes(classes, settings)
    max_steps = _number(settings, "max_steps", default_steps)
    if max_steps < 1 or max_steps != int(max_steps):
        raise EnvironmentConfigError(f"max_steps must be a positive integer, got {settings['max_steps']!r}")
    step_reward = _number(settings, "step_reward", -1.0)
    return env_class(layout, config, num_envs, seed, int(max_steps), step_reward)


def _number(settings: Mapping[str, Any], key: str, default: float) -> float:
    value = settings.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise EnvironmentConfigError(f"setting {key} must be a number, got {value!r}")
    return float(value)


__all__ = [
    "CRAFTING_ID",
    "TURTLEBOT_ID",
    "CraftingEnv",
    "CraftingLayout",
    "CraftingVecEnv",
    "EnvStep",
    "EnvironmentConfigError",
    "TurtlebotEnv",
    "TurtlebotVecEnv",
    "UnknownEnvironment",
    "make_vec_env",
]
