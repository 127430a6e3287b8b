"""Environments the runtime ships, built from a plan's classes, task config and settings by `make_vec_env`.

Ids (each also registered with gymnasium; `gym.make(id)` without arguments gives the paper's target task
for the robot envs):
- "agcl/Crafting-v0": the crafting gridworld (`runtime.envs.single`, `runtime.envs.vector`);
- "agcl/Turtlebot-v0": the same task for a wheeled robot in PyBullet (`runtime.envs.bullet_turtlebot`);
- "agcl/TurtlebotSurrogate-v0": its kinematic surrogate without a physics engine (`runtime.envs.turtlebot`);
- "agcl/PandaPickPlace-v0": a Panda arm reaching, picking and placing in PyBullet (`runtime.envs.panda`).

The settings each accepts are declared in `agcl_dsl.environments` (what `agclc check` reads); an undeclared
one is refused here too. Read here: `max_steps` (default 150 on the grid, 300 for the Turtlebot, 100 for the
Panda) and `step_reward` (default −1); the crafting worlds' `recipe.<class>`, `craft_station` and
`beam_encoding` (see `runtime.envs.layout`), the Panda's `max_objects` (`runtime.envs.panda`); `goal_reward`
belongs to the env × DFA product and is accepted here unread.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import gymnasium as gym

from agcl_dsl.environments import ENVIRONMENTS, unknown_settings
from agcl_dsl.plan import PlanClass
from runtime.envs.bullet_turtlebot import TurtlebotEnv, TurtlebotVecEnv
from runtime.envs.crafting import CraftingEnv, CraftingLayout, CraftingVecEnv, EnvStep
from runtime.envs.errors import EnvironmentConfigError, UnknownEnvironment
from runtime.envs.panda import PandaLayout, PandaPickPlaceEnv, PandaPickPlaceVecEnv
from runtime.envs.turtlebot import SurrogateTurtlebotEnv, SurrogateTurtlebotVecEnv

CRAFTING_ID = "agcl/Crafting-v0"
TURTLEBOT_ID = "agcl/Turtlebot-v0"
SURROGATE_ID = "agcl/TurtlebotSurrogate-v0"
PANDA_ID = "agcl/PandaPickPlace-v0"
VecEnv = CraftingVecEnv | TurtlebotVecEnv | SurrogateTurtlebotVecEnv | PandaPickPlaceVecEnv
Builder = Callable[
    [tuple[PlanClass, ...], Mapping[str, float], int, int, Mapping[str, Any], int, float], VecEnv
]


def _crafting(env_class: type) -> Builder:
    def build(classes, config, num_envs, seed, settings, max_steps, step_reward):
        layout = CraftingLayout.from_classes(classes, settings)
        return env_class(layout, config, num_envs, seed, max_steps, step_reward)

    return build


def _panda(classes, config, num_envs, seed, settings, max_steps, step_reward):
    layout = PandaLayout.from_classes(classes, settings)
    return PandaPickPlaceVecEnv(layout, config, num_envs, seed, max_steps, step_reward)


VECTOR_ENVS: dict[str, tuple[Builder, int]] = {  # the builder and the default max_steps
    CRAFTING_ID: (_crafting(CraftingVecEnv), 150),
    TURTLEBOT_ID: (_crafting(TurtlebotVecEnv), 300),
    SURROGATE_ID: (_crafting(SurrogateTurtlebotVecEnv), 300),
    PANDA_ID: (_panda, 100),
}
KNOWN_ENVIRONMENTS = tuple(VECTOR_ENVS)  # the language's catalogue lists the same ids (a test checks)

GYM_ENTRY_POINTS = {
    CRAFTING_ID: "runtime.envs.single:CraftingEnv",
    TURTLEBOT_ID: "runtime.envs.bullet_turtlebot:TurtlebotEnv",
    SURROGATE_ID: "runtime.envs.turtlebot:SurrogateTurtlebotEnv",
    PANDA_ID: "runtime.envs.panda:PandaPickPlaceEnv",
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
) -> VecEnv:
    """The vectorised env `env_id` for one task (config = its OOMDP initial state)."""
    if env_id not in VECTOR_ENVS:
        raise UnknownEnvironment(env_id, KNOWN_ENVIRONMENTS)
    build, default_steps = VECTOR_ENVS[env_id]
    unknown = unknown_settings(env_id, settings)
    if unknown:
        raise EnvironmentConfigError(
            f"{env_id} has no setting {', '.join(map(repr, unknown))} "
            f"(settings: {ENVIRONMENTS[env_id].describe_settings()})"
        )
    max_steps = _number(settings, "max_steps", default_steps)
    if max_steps < 1 or max_steps != int(max_steps):
        raise EnvironmentConfigError(f"max_steps must be a positive integer, got {settings['max_steps']!r}")
    step_reward = _number(settings, "step_reward", -1.0)
    return build(classes, config, num_envs, seed, settings, int(max_steps), step_reward)


def _number(settings: Mapping[str, Any], key: str, default: float) -> float:
    value = settings.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise EnvironmentConfigError(f"setting {key} must be a number, got {value!r}")
    return float(value)


__all__ = [
    "CRAFTING_ID",
    "PANDA_ID",
    "SURROGATE_ID",
    "TURTLEBOT_ID",
    "CraftingEnv",
    "CraftingLayout",
    "CraftingVecEnv",
    "EnvStep",
    "EnvironmentConfigError",
    "PandaPickPlaceEnv",
    "PandaPickPlaceVecEnv",
    "SurrogateTurtlebotEnv",
    "SurrogateTurtlebotVecEnv",
    "TurtlebotEnv",
    "TurtlebotVecEnv",
    "UnknownEnvironment",
    "make_vec_env",
]
