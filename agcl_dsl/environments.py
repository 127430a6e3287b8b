"""The catalogue of environment ids the runtime provides: per id, the settings it accepts, their defaults,
and which of the compiler's models describe it.

`agclc check` reads it (an unknown id is warning W002; an unknown setting of a known id is error E019) and the
runtime (`runtime.envs.make_vec_env`) refuses the same settings, so the two agree. `events_per_step` is the
language's own setting (how many events a step may carry) and is accepted for every environment.

Each entry names the shipped example whose `target` is the paper's target task for its domain
(`example_path`): `gym.make(id)` without arguments builds that task. The examples are package data: a wheel
carries a copy in `agcl_dsl/examples/` (made by setup.py from the top-level `examples/`, their only source),
a source checkout or an editable install reads the top-level `examples/`.

The compiler asks an entry, never an id, what it knows of an environment: `buildability` names the rule that
says which tasks the environment can build (`agcl_dsl.layout.GRID` for the crafting grid, imported when first
asked for, so `agclc check` does not load it), and `cost_model` says whether the compiler's interaction laws
(`solver.cost`, `solver.total_cost`) describe it. `EnvironmentConfigError` is the error of an environment part
that cannot be built, raised by those rules and by the runtime's environments alike.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from agcl_dsl.diagnostics import UserError

if TYPE_CHECKING:
    from agcl_dsl.plan import PlanClass

CRAFTING_ID = "agcl/Crafting-v0"
TURTLEBOT_ID = "agcl/Turtlebot-v0"
SURROGATE_ID = "agcl/TurtlebotSurrogate-v0"
PANDA_ID = "agcl/PandaPickPlace-v0"
LANGUAGE_SETTINGS: tuple[str, ...] = ("events_per_step",)
DEFAULT_STEP_REWARD = -1.0  # `step_reward` when the settings do not say (every environment)
DEFAULT_GOAL_REWARD = 1000.0  # `goal_reward`, the env × DFA product's, when the settings do not say


class EnvironmentConfigError(UserError, ValueError):
    """A plan's environment part cannot be built; the message says what and how to fix it."""

    default_code = "E210"
    default_path = "$.environment"


@dataclass(frozen=True, slots=True)
class Buildability:
    """Which tasks an environment can build, asked of the environment's own checks.

    `floors()`: per parameter reference (`class.param`), the least value the environment accepts in any task
    of a plan with these classes (a noisy range is never widened below it). `unrealisable(classes, settings,
    config)`: why it cannot build the task with initial state `config` (None when it can, and None when it
    refuses the classes or settings whatever the task: that is no task's fault, and `agcl run` reports it)."""

    floors: Callable[[tuple[PlanClass, ...]], Mapping[str, float]]
    unrealisable: Callable[[tuple[PlanClass, ...], Mapping[str, Any], Mapping[str, float]], str | None]


@dataclass(frozen=True, slots=True)
class EnvironmentEntry:
    id: str
    settings: tuple[str, ...]  # the keys it accepts
    prefixes: tuple[str, ...] = ()  # families of keys it accepts (`recipe.` for `recipe.<class>`)
    summary: str = ""
    example: str = ""  # the shipped example (in examples/) whose target is the paper's target task
    max_steps: int = 150  # the episode's length when the settings do not say (`max_steps`)
    step_reward: float = DEFAULT_STEP_REWARD  # `step_reward` when the settings do not say
    goal_reward: float = DEFAULT_GOAL_REWARD  # `goal_reward` when the settings do not say
    buildability: str | None = None  # "module:NAME" of its `Buildability`; None: it builds every task
    cost_model: bool = False  # whether `solver.cost` and `solver.total_cost` model its interactions
    movable_goal: bool = False  # whether the option `hindsight` can move its goal (runtime.hindsight)

    def build_rule(self) -> Buildability | None:
        """The rule of which tasks it can build (imported when first asked for), or None: it builds every
        task within the parameters' bounds."""
        if self.buildability is None:
            return None
        module, name = self.buildability.split(":")
        rule = getattr(importlib.import_module(module), name)
        assert isinstance(rule, Buildability), f"{self.buildability} is not a Buildability"
        return rule

    def accepts(self, key: str) -> bool:
        return key in self.settings or key in LANGUAGE_SETTINGS or key.startswith(self.prefixes)

    def describe_settings(self) -> str:
        return ", ".join((*self.settings, *(f"{p}<class>" for p in self.prefixes)))


_CRAFTING_SETTINGS = (
    "max_steps",
    "step_reward",
    "goal_reward",
    "craft_station",
    "beam_encoding",
    "action_repeat",
)
ENVIRONMENTS: dict[str, EnvironmentEntry] = {
    e.id: e
    for e in (
        EnvironmentEntry(
            CRAFTING_ID,
            _CRAFTING_SETTINGS,
            ("recipe.",),
            "the crafting gridworld",
            "pogo_stick.agcl",
            buildability="agcl_dsl.layout:GRID",
            cost_model=True,
        ),
        EnvironmentEntry(
            TURTLEBOT_ID,
            _CRAFTING_SETTINGS,
            ("recipe.",),
            "Crafter-Turtlebot in PyBullet",
            "turtlebot.agcl",
            300,
        ),
        EnvironmentEntry(
            SURROGATE_ID,
            _CRAFTING_SETTINGS,
            ("recipe.",),
            "the kinematic surrogate of agcl/Turtlebot-v0 (no physics engine)",
            "turtlebot.agcl",
            300,
        ),
        EnvironmentEntry(
            PANDA_ID,
            (
                "max_steps",
                "step_reward",
                "goal_reward",
                "max_objects",
                "action_repeat",
                "reach_radius",
                "grasp_tolerance",
                "place_tolerance",
            ),
            (),
            "a Panda arm reaching, picking and placing, in PyBullet",
            "panda.agcl",
            100,
            movable_goal=True,
        ),
    )
}
KNOWN_ENVIRONMENTS: tuple[str, ...] = tuple(ENVIRONMENTS)


def unknown_settings(env_id: str, keys: object) -> list[str]:
    """The keys among `keys` that environment `env_id` does not accept (none for an unknown id)."""
    entry = ENVIRONMENTS.get(env_id)
    return [] if entry is None else sorted(k for k in keys if not entry.accepts(k))  # type: ignore[attr-defined]


def build_rule(env_id: str) -> Buildability | None:
    """Which tasks environment `env_id` can build (None: every task; an unknown id states no rule)."""
    found = ENVIRONMENTS.get(env_id)
    return None if found is None else found.build_rule()


def has_cost_model(env_id: str) -> bool:
    """Whether the compiler's interaction laws (`solver.cost`, `solver.total_cost`) describe `env_id`."""
    found = ENVIRONMENTS.get(env_id)
    return found is not None and found.cost_model


def examples_dir() -> Path:
    """Where the shipped examples are: inside the installed package (`agcl_dsl/examples/`, a wheel's copy),
    else the source checkout's top-level `examples/`."""
    installed = resources.files("agcl_dsl") / "examples"
    if installed.is_dir():
        return Path(str(installed))
    return Path(__file__).resolve().parent.parent / "examples"


def example_path(env_id: str) -> Path:
    """The shipped example whose target is environment `env_id`'s target task (KeyError: an unknown id)."""
    return examples_dir() / ENVIRONMENTS[env_id].example
