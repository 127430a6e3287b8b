"""The catalogue of environment ids the runtime provides and the settings each accepts.

`agclc check` reads it (an unknown id is warning W002; an unknown setting of a known id is error E019) and the
runtime (`runtime.envs.make_vec_env`) refuses the same settings, so the two agree. `events_per_step` is the
language's own setting (how many events a step may carry) and is accepted for every environment.

Each entry names the shipped example whose `target` is the paper's target task for its domain
(`example_path`): `gym.make(id)` without arguments builds that task. The examples are package data: a wheel
carries a copy in `agcl_dsl/examples/` (made by setup.py from the top-level `examples/`, their only source),
a source checkout or an editable install reads the top-level `examples/`.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

LANGUAGE_SETTINGS: tuple[str, ...] = ("events_per_step",)
DEFAULT_STEP_REWARD = -1.0  # `step_reward` when the settings do not say (every environment)
DEFAULT_GOAL_REWARD = 1000.0  # `goal_reward`, the env × DFA product's, when the settings do not say


@dataclass(frozen=True, slots=True)
class EnvironmentEntry:
    id: str
    settings: tuple[str, ...]  # the keys it accepts
    prefixes: tuple[str, ...] = ()  # families of keys it accepts (`recipe.` for `recipe.<class>`)
    summary: str = ""
    example: str = ""  # the shipped example (in examples/) whose target is the paper's target task
    max_steps: int = 150  # the episode's length when the settings do not say (`max_steps`)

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
            "agcl/Crafting-v0", _CRAFTING_SETTINGS, ("recipe.",), "the crafting gridworld", "pogo_stick.agcl"
        ),
        EnvironmentEntry(
            "agcl/Turtlebot-v0",
            _CRAFTING_SETTINGS,
            ("recipe.",),
            "Crafter-Turtlebot in PyBullet",
            "turtlebot.agcl",
            300,
        ),
        EnvironmentEntry(
            "agcl/TurtlebotSurrogate-v0",
            _CRAFTING_SETTINGS,
            ("recipe.",),
            "the kinematic surrogate of agcl/Turtlebot-v0 (no physics engine)",
            "turtlebot.agcl",
            300,
        ),
        EnvironmentEntry(
            "agcl/PandaPickPlace-v0",
            ("max_steps", "step_reward", "goal_reward", "max_objects", "action_repeat"),
            (),
            "a Panda arm reaching, picking and placing, in PyBullet",
            "panda.agcl",
            100,
        ),
    )
}
KNOWN_ENVIRONMENTS: tuple[str, ...] = tuple(ENVIRONMENTS)


def unknown_settings(env_id: str, keys: object) -> list[str]:
    """The keys among `keys` that environment `env_id` does not accept (none for an unknown id)."""
    entry = ENVIRONMENTS.get(env_id)
    return [] if entry is None else sorted(k for k in keys if not entry.accepts(k))  # type: ignore[attr-defined]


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
