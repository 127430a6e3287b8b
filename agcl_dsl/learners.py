"""The registry of learners: each algorithm the runtime trains with, and its options (type, range, default).

The one place these facts are written. `agclc check` reads it to validate `training { }` (an unknown
algorithm is error E028, an option the algorithm does not have is E019, a value of the wrong type or out of
range E026/E027), and the runtime's `runtime.dqn.DQNConfig` takes its defaults from it (its field set is the
`dqn` entry's options; tests/runtime/test_registries.py binds the two). It imports nothing heavy (no
torch), so the language reads it without the runtime.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

OptionKind = Literal["int", "float", "bool", "widths"]  # widths: layer widths, written "64,64" or "64x64"


@dataclass(frozen=True, slots=True)
class Option:
    name: str
    kind: OptionKind
    default: int | float | bool | tuple[int, ...]
    lo: float | None = None  # bounds of an int / float, inclusive
    hi: float | None = None
    lo_open: bool = False  # the value must be greater than `lo`
    doc: str = ""


@dataclass(frozen=True, slots=True)
class Learner:
    name: str
    options: tuple[Option, ...]
    summary: str = ""

    def option(self, name: str) -> Option | None:
        return next((o for o in self.options if o.name == name), None)

    @property
    def option_names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.options)

    @property
    def defaults(self) -> dict[str, int | float | bool | tuple[int, ...]]:
        return {o.name: o.default for o in self.options}


_DQN_OPTIONS = (
    Option("hidden", "widths", (64, 64), doc="hidden layer widths of the Q-network"),
    Option("lr", "float", 1e-3, lo=0, lo_open=True, doc="Adam's learning rate"),
    Option("gamma", "float", 0.98, lo=0, hi=1, doc="discount"),
    Option("batch_size", "int", 128, lo=1),
    Option("buffer_size", "int", 50_000, lo=1, doc="replay capacity (transitions)"),
    Option("learning_starts", "int", 1_000, lo=0, doc="interactions per task before the first update"),
    Option(
        "interactions_per_update",
        "int",
        2,
        lo=1,
        doc="the update ratio: one gradient step per this many env interactions",
    ),
    Option("target_update", "int", 250, lo=1, doc="gradient steps between target-network syncs"),
    Option("double_dqn", "bool", True),
    Option("huber_delta", "float", 1.0, lo=0, lo_open=True),
    Option("max_grad_norm", "float", 10.0, lo=0, lo_open=True),
    Option("eps_start", "float", 1.0, lo=0, hi=1, doc="ε at the start of a task learned from scratch"),
    Option(
        "eps_start_transfer", "float", 0.5, lo=0, hi=1, doc="ε at the start of a task from transferred values"
    ),
    Option("eps_end", "float", 0.05, lo=0, hi=1),
    Option("eps_decay", "int", 20_000, lo=0, doc="interactions over which ε decays linearly to eps_end"),
    Option("num_envs", "int", 16, lo=1),
    Option(
        "reward_scale",
        "float",
        0.01,
        lo=0,
        lo_open=True,
        doc="rewards are multiplied by this before learning",
    ),
    Option(
        "distill_before_training",
        "bool",
        True,
        doc="a task's initial Σβ·Q network wider than `hidden` is distilled to `hidden` before it trains "
        "(false: it trains the stacked network, and only a finished task wider than distill_width_factor × "
        "the base width is distilled before it is handed on)",
    ),
    Option("distill_width_factor", "float", 4.0, lo=1),
    Option("distill_steps", "int", 2_000, lo=0),
    Option("distill_batch", "int", 256, lo=1),
    Option("distill_states", "int", 10_000, lo=1, doc="replay states a finished source task keeps"),
    Option("log_every", "int", 1_024, lo=1, doc="interactions between learning-curve points"),
    Option("plateau_stop", "bool", True, doc="a source task also stops when its curve has plateaued"),
    Option("plateau_window", "int", 10, lo=1, doc="curve points (log_every interactions apart)"),
    Option("plateau_min_delta", "float", 0.05, lo=0, doc="the least gain of the best rolling success"),
    Option("plateau_min_interactions", "int", 20_000, lo=0, doc="no plateau stop before this many"),
    Option(
        "plateau_min_success",
        "float",
        0.0,
        lo=0,
        hi=1,
        doc="no plateau stop while the best rolling success so far is below this: a curve that has not "
        "left the floor has not begun to learn (0: the rule as without it)",
    ),
    Option(
        "drop_failed_sources",
        "bool",
        True,
        doc="a source that missed its threshold with a final rolling success below failed_source_floor is "
        "left out of its successors' Σβ·Q, the other β renormalised",
    ),
    Option("failed_source_floor", "float", 0.1, lo=0, hi=1),
)

LEARNERS: dict[str, Learner] = {
    entry.name: entry for entry in (Learner("dqn", _DQN_OPTIONS, "Double DQN (runtime/dqn.py)"),)
}
KNOWN_ALGORITHMS: tuple[str, ...] = tuple(LEARNERS)
DEFAULT_ALGORITHM = "dqn"


def parse_widths(value: object) -> tuple[int, ...]:
    """Layer widths from "64,64", "64x64" or a sequence of integers; raises ValueError otherwise."""
    parts = str(value).replace("x", ",").split(",") if isinstance(value, str) else value
    widths = tuple(int(v) for v in parts)  # type: ignore[union-attr]
    if not widths or min(widths) < 1:
        raise ValueError(f"layer widths must be positive integers, not {value!r}")
    return widths
