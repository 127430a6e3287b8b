"""Environments the runtime ships, built from a plan's classes, task config and settings by `make_vec_env`.

Ids (each also registered with gymnasium):
- "agcl/Crafting-v0": the crafting gridworld (`runtime.envs.single`, `runtime.envs.vector`);
- "agcl/Turtlebot-v0": the same task for a wheeled robot in PyBullet (`runtime.envs.bullet_turtlebot`);
- "agcl/TurtlebotSurrogate-v0": its kinematic surrogate without a physics engine (`runtime.envs.turtlebot`);
- "agcl/PandaPickPlace-v0": a Panda arm reaching, picking and placing in PyBullet (`runtime.envs.panda`).

`gym.make(id)` builds the single (gymnasium) env through `make_env`: without arguments, for the paper's target
task of the id's domain (the `target` of the shipped example the catalogue names, read by the front end when
first asked for: `runtime.envs.tasks`); `gym.make(id, plan="plan.json", task="n3")` for any task (vertex) of
a compiled plan (`task` defaults to "target"); `gym.make(id, layout=..., config=...)` from its parts. Keyword
arguments of the env class (`max_steps`, `step_reward`, `seed`, `stream`, ...) override what the task says.
The env is the environment alone: the objective's DFA, the goal reward and the termination on success belong
to the env × DFA product (`runtime.product`), which `agcl run` builds around it.

The settings each accepts are declared in `agcl_dsl.environments` (what `agclc check` reads); an undeclared
one is refused here too. Read here: `max_steps` (the catalogue's default: 150 on the grid, 300 for the
Turtlebot, 100 for the Panda) and `step_reward` (default −1); the crafting worlds' `recipe.<class>`,
`craft_station` and `beam_encoding` (see `agcl_dsl.layout`), the Panda's `max_objects` and goal
tolerances `reach_radius`, `grasp_tolerance`, `place_tolerance` (cm; `runtime.envs.panda`), and every env's
`action_repeat` (default 1; k > 1 wraps the vectorised env in
`runtime.envs.repeat.RepeatVecEnv`, each action applied up to k env steps, and the gymnasium form in
`runtime.envs.repeat.RepeatAction`, the same rule for one env);
`goal_reward` belongs to the env × DFA product and is accepted here unread.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import gymnasium as gym

from agcl_dsl.environments import (
    CRAFTING_ID,
    ENVIRONMENTS,
    PANDA_ID,
    SURROGATE_ID,
    TURTLEBOT_ID,
    unknown_settings,
)
from agcl_dsl.plan import PlanClass
from runtime.envs.crafting import CraftingEnv, CraftingLayout, CraftingVecEnv, EnvStep
from runtime.envs.errors import EnvironmentConfigError, UnknownEnvironment, UnknownTask
from runtime.envs.repeat import MAX_ACTION_REPEAT, RepeatAction, RepeatVecEnv
from runtime.envs.tasks import EnvTask, example_task, plan_task
from runtime.envs.turtlebot import SurrogateTurtlebotEnv, SurrogateTurtlebotVecEnv

if TYPE_CHECKING:
    from runtime.envs.bullet_turtlebot import TurtlebotEnv, TurtlebotVecEnv
    from runtime.envs.panda import PandaLayout, PandaPickPlaceEnv, PandaPickPlaceVecEnv

    VecEnv = CraftingVecEnv | TurtlebotVecEnv | SurrogateTurtlebotVecEnv | PandaPickPlaceVecEnv | RepeatVecEnv
    Layout = CraftingLayout | PandaLayout
    SingleEnv = CraftingEnv | TurtlebotEnv | SurrogateTurtlebotEnv | PandaPickPlaceEnv

_PYBULLET_CLASSES = {  # exported names of the PyBullet domains, imported when first asked for (`__getattr__`)
    "TurtlebotEnv": "runtime.envs.bullet_turtlebot",
    "TurtlebotVecEnv": "runtime.envs.bullet_turtlebot",
    "PandaLayout": "runtime.envs.panda",
    "PandaPickPlaceEnv": "runtime.envs.panda",
    "PandaPickPlaceVecEnv": "runtime.envs.panda",
}


def __getattr__(name: str) -> Any:
    if name in _PYBULLET_CLASSES:
        return getattr(importlib.import_module(_PYBULLET_CLASSES[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _deferred(name: str, method: str | None = None) -> Callable[..., Any]:
    """The class `name` of `_PYBULLET_CLASSES` (or its `method`), imported when first called: the PyBullet
    domains load PyBullet only when one of their envs is built (so `agclc compile`, which asks
    `agcl_dsl.layout` whether a crafting world can be built, and a gridworld run never import it)."""

    def call(*args: Any, **kwargs: Any) -> Any:
        found = __getattr__(name)
        return (found if method is None else getattr(found, method))(*args, **kwargs)

    call.__qualname__ = call.__name__ = name if method is None else f"{name}.{method}"
    return call


@dataclass(frozen=True, slots=True)
class EnvKind:
    """How one id is built: its layout from the plan's classes, its vectorised and its single form (its
    default episode length is the catalogue's, `agcl_dsl.environments`)."""

    layout: Callable[[tuple[PlanClass, ...], Mapping[str, Any]], Layout]
    vec: Callable[..., VecEnv]  # (layout, config, num_envs, seed, max_steps, step_reward)
    single: Callable[..., SingleEnv]  # (layout=, config=, max_steps=, step_reward=, seed=, stream=, ...)


ENVS: dict[str, EnvKind] = {
    CRAFTING_ID: EnvKind(CraftingLayout.from_classes, CraftingVecEnv, CraftingEnv),
    TURTLEBOT_ID: EnvKind(
        CraftingLayout.from_classes,
        _deferred("TurtlebotVecEnv"),
        _deferred("TurtlebotEnv"),
    ),
    SURROGATE_ID: EnvKind(CraftingLayout.from_classes, SurrogateTurtlebotVecEnv, SurrogateTurtlebotEnv),
    PANDA_ID: EnvKind(
        _deferred("PandaLayout", "from_classes"),
        _deferred("PandaPickPlaceVecEnv"),
        _deferred("PandaPickPlaceEnv"),
    ),
}
KNOWN_ENVIRONMENTS = tuple(ENVS)  # the language's catalogue lists the same ids (a test checks)
GYM_ENTRY_POINT = "runtime.envs:make_env"  # every id, told apart by its `env_id` keyword


def _register_with_gymnasium() -> None:
    for env_id in ENVS:
        if env_id not in gym.registry:
            gym.register(env_id, entry_point=GYM_ENTRY_POINT, kwargs={"env_id": env_id})


def _kind(env_id: str) -> EnvKind:
    if env_id not in ENVS:
        raise UnknownEnvironment(env_id, KNOWN_ENVIRONMENTS)
    return ENVS[env_id]


def _steps_and_reward(env_id: str, settings: Mapping[str, Any]) -> tuple[int, float]:
    """`max_steps` and `step_reward` of `settings` (the catalogue's defaults when they do not say), after
    refusing the settings `env_id` does not declare."""
    unknown = unknown_settings(env_id, settings)
    if unknown:
        raise EnvironmentConfigError(
            f"{env_id} has no setting {', '.join(map(repr, unknown))} "
            f"(settings: {ENVIRONMENTS[env_id].describe_settings()})"
        )
    max_steps = _number(settings, "max_steps", ENVIRONMENTS[env_id].max_steps)
    if max_steps < 1 or max_steps != int(max_steps):
        raise EnvironmentConfigError(f"max_steps must be a positive integer, got {settings['max_steps']!r}")
    return int(max_steps), _number(settings, "step_reward", ENVIRONMENTS[env_id].step_reward)


def episode_horizon(env_id: str, settings: Mapping[str, Any]) -> int:
    """The most env steps an episode of `env_id` lasts under `settings`: `max_steps`, the catalogue's
    default when the settings do not say (the settings are checked as `make_vec_env` checks them)."""
    return _steps_and_reward(env_id, settings)[0]


def make_vec_env(
    env_id: str,
    classes: tuple[PlanClass, ...],
    config: Mapping[str, float],
    num_envs: int,
    seed: int,
    settings: Mapping[str, Any],
) -> VecEnv:
    """The vectorised env `env_id` for one task (config = its OOMDP initial state)."""
    kind = _kind(env_id)
    max_steps, step_reward = _steps_and_reward(env_id, settings)
    repeat = action_repeat(settings)
    vec = kind.vec(kind.layout(classes, settings), config, num_envs, seed, max_steps, step_reward)
    return vec if repeat == 1 else RepeatVecEnv(vec, repeat)


def action_repeat(settings: Mapping[str, Any]) -> int:
    """The setting `action_repeat` (default 1: none), a whole number in [1, MAX_ACTION_REPEAT]."""
    value = settings.get("action_repeat", 1)
    if isinstance(value, bool) or not isinstance(value, int | float) or value != int(value):
        raise EnvironmentConfigError(f"action_repeat must be a whole number, got {value!r}")
    if not 1 <= value <= MAX_ACTION_REPEAT:
        raise EnvironmentConfigError(f"action_repeat must be in [1, {MAX_ACTION_REPEAT}], got {value!r}")
    return int(value)


def make_env(
    env_id: str, plan: str | Path | None = None, task: str | None = None, **kwargs: Any
) -> SingleEnv | RepeatAction:
    """The single env `env_id` (what `gym.make` calls; the module docstring says which task it is for)."""
    kind = _kind(env_id)
    if plan is None and task is not None:
        raise UnknownTask(f"task={task!r} names a task of a plan: give plan='plan.json' too")
    if plan is None and ("layout" in kwargs or "config" in kwargs):
        return kind.single(**kwargs)
    spec: EnvTask = example_task(env_id) if plan is None else plan_task(plan, task or "target")
    settings = dict(spec.settings)
    max_steps, step_reward = _steps_and_reward(env_id, settings)
    repeat = action_repeat(settings)
    built = {
        "layout": kind.layout(spec.classes, settings),
        "config": dict(spec.initial),
        "max_steps": max_steps,
        "step_reward": step_reward,
    }
    env = kind.single(**{**built, **kwargs})
    return env if repeat == 1 else RepeatAction(env, repeat)


_register_with_gymnasium()


def _number(settings: Mapping[str, Any], key: str, default: float) -> float:
    value = settings.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise EnvironmentConfigError(f"setting {key} must be a number, got {value!r}")
    try:
        return float(value)
    except OverflowError:  # an integer of more digits than a float holds
        raise EnvironmentConfigError(
            f"setting {key} is too large a number ({len(str(value))} digits)"
        ) from None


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
    "EnvTask",
    "PandaPickPlaceEnv",
    "PandaPickPlaceVecEnv",
    "SurrogateTurtlebotEnv",
    "SurrogateTurtlebotVecEnv",
    "TurtlebotEnv",
    "TurtlebotVecEnv",
    "UnknownEnvironment",
    "UnknownTask",
    "action_repeat",
    "episode_horizon",
    "make_env",
    "make_vec_env",
]
