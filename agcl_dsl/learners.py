"""The registry of learners: each algorithm the runtime trains with, and its options (type, bounds, default).

The one place these facts are written, and `Option.check` the one place a value is checked against them.
`agclc check` calls it to validate `training { }` (an unknown algorithm is error E028, an option the
algorithm does not have is E019, a value of the wrong type E026, out of bounds E027, at the setting's
line:col), and the runtime's `runtime.dqn.DQNConfig` takes its defaults from the table and checks its
values with it too (E213 at `$.training.options.NAME`; its field set is the `dqn` entry's options;
tests/runtime/test_registries.py binds the two). The bounds include the runtime's caps: the upper bounds
keep a plan from allocating without limit (`num_envs` ≤ 1024, `buffer_size` ≤ 10^7, …), so `agclc check`
refuses what `agcl run` would. It imports nothing heavy (no torch), so the language reads it without the
runtime.
"""

from __future__ import annotations

import math
import numbers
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

    def check(self, value: object) -> int | float | bool | tuple[int, ...]:
        """`value` as the option holds it (an int, a finite float, a bool, a tuple of layer widths), or
        `OptionValueError`: E026 when it is not of the option's type (a bool is no number, 2.5 and 16.0 are
        no int, text is no value: `parse` reads text), E027 when it is outside the bounds."""
        if self.kind == "bool":
            if isinstance(value, bool):
                return value
            raise OptionValueError(self, value, "E026")
        if self.kind == "widths":
            if isinstance(value, str | bytes) or not isinstance(value, tuple | list):
                raise OptionValueError(self, value, "E026")
            if not value or any(
                isinstance(v, bool) or not isinstance(v, numbers.Integral) or v < 1 for v in value
            ):
                raise OptionValueError(self, value, "E026")  # widths are positive integers
            return tuple(int(v) for v in value)  # type: ignore[arg-type]
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise OptionValueError(self, value, "E026")
        if self.kind == "int":
            if not isinstance(value, numbers.Integral):
                raise OptionValueError(self, value, "E026")
            number: int | float = int(value)
        else:
            number = float(value)
            if not math.isfinite(number):
                raise OptionValueError(self, value, "E026")
        if self.lo is not None and self.lo_open and number <= self.lo:
            raise OptionValueError(self, value, "E027", f"greater than {_fmt(self.lo)}")
        if self.lo is not None and number < self.lo:
            raise OptionValueError(self, value, "E027", f"at least {_fmt(self.lo)}")
        if self.hi is not None and number > self.hi:
            raise OptionValueError(self, value, "E027", f"at most {_fmt(self.hi)}")
        return number

    def parse(self, text: str) -> int | float | bool | tuple[int, ...]:
        """The value `text` writes ("16", "1e-3", "true"/"false"/"1"/"0"/"yes"/"no"/"on"/"off", "64,64" or
        "64x64"), unchecked against the bounds; `OptionValueError` (E026) when it writes none."""
        try:
            if self.kind == "bool":
                word = text.strip().lower()
                if word in ("true", "1", "yes", "on", "false", "0", "no", "off"):
                    return word in ("true", "1", "yes", "on")
                raise ValueError(text)
            if self.kind == "widths":
                parts = text.replace("x", ",").split(",")
                return tuple(int(v) for v in parts)
            return int(text) if self.kind == "int" else float(text)
        except ValueError:
            raise OptionValueError(self, text, "E026") from None

    @property
    def interval(self) -> str:
        """The bounds as an interval, "[1, 1024]", "(0, 10]" ("" for an option without bounds)."""
        if self.lo is None and self.hi is None:
            return ""
        lo = "(-inf" if self.lo is None else ("(" if self.lo_open else "[") + _fmt(self.lo)
        return f"{lo}, {'inf)' if self.hi is None else _fmt(self.hi) + ']'}"


class OptionValueError(ValueError):
    """A value an option cannot take: `code` is E026 (not of the option's type) or E027 (out of its bounds,
    `bound` says which: "at least 1", "greater than 0", "at most 1024"). Each side words it in its own style
    (the language at the setting's line:col, the runtime at the option's JSON path)."""

    def __init__(self, option: Option, value: object, code: Literal["E026", "E027"], bound: str = ""):
        self.option, self.value, self.code, self.bound = option, value, code, bound
        what = f"must be {bound}" if code == "E027" else f"is not of type {option.kind}"
        super().__init__(f"option {option.name} {what}, not {value!r}")


def _fmt(bound: float) -> str:
    """A bound as written in messages: 1024, 0, 0.001, 1e+12."""
    if float(bound).is_integer() and abs(bound) < 1e7:
        return str(int(bound))
    return f"{bound:g}"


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


# Every numeric option is bounded on both sides: the upper bounds are the runtime's caps (sizes and counts
# at most what memory and time allow, so a plan cannot allocate without limit; rates and success levels in
# [0, 1]). `hidden`'s widths are positive integers.
_DQN_OPTIONS = (
    Option("hidden", "widths", (64, 64), doc="hidden layer widths of the Q-network"),
    Option("lr", "float", 1e-3, lo=0, lo_open=True, hi=10, doc="Adam's learning rate"),
    Option("gamma", "float", 0.98, lo=0, hi=1, doc="discount"),
    Option(
        "n_step",
        "int",
        1,
        lo=1,
        hi=32,
        doc="the TD target's return spans up to this many steps of a sub-env before it bootstraps, fewer "
        "where the episode ends (1: the one-step target)",
    ),
    Option(
        "hindsight",
        "bool",
        False,
        doc="also store each failed episode relabelled with the last goal it achieved (HER's final "
        "strategy; an environment with a movable goal: agcl/PandaPickPlace-v0)",
    ),
    Option("batch_size", "int", 128, lo=1, hi=65_536),
    Option("buffer_size", "int", 50_000, lo=1, hi=10_000_000, doc="replay capacity (transitions)"),
    Option(
        "learning_starts", "int", 1_000, lo=0, hi=10**12, doc="interactions per task before the first update"
    ),
    Option(
        "interactions_per_update",
        "int",
        2,
        lo=1,
        hi=10**9,
        doc="the update ratio: one gradient step per this many env interactions",
    ),
    Option("target_update", "int", 250, lo=1, hi=10**9, doc="gradient steps between target-network syncs"),
    Option("double_dqn", "bool", True),
    Option("huber_delta", "float", 1.0, lo=0, lo_open=True, hi=1e12),
    Option("max_grad_norm", "float", 10.0, lo=0, lo_open=True, hi=1e12),
    Option("eps_start", "float", 1.0, lo=0, hi=1, doc="ε at the start of a task learned from scratch"),
    Option(
        "eps_start_transfer", "float", 0.5, lo=0, hi=1, doc="ε at the start of a task from transferred values"
    ),
    Option("eps_end", "float", 0.05, lo=0, hi=1),
    Option(
        "eps_decay",
        "int",
        20_000,
        lo=0,
        hi=10**12,
        doc="interactions over which ε decays linearly to eps_end",
    ),
    Option(
        "eps_decay_horizons",
        "float",
        0.0,
        lo=0,
        hi=1e6,
        doc="when > 0, ε decays over this many episode horizons per sub-env instead of eps_decay: "
        "eps_decay_horizons × max_steps × num_envs interactions of the task (0: eps_decay)",
    ),
    Option(
        "eps_by_node",
        "bool",
        False,
        doc="each sub-env's ε follows the interactions the task has spent in its current DFA node, so a "
        "node first reached late (after a pick) starts exploring afresh (false: the task's interactions)",
    ),
    Option("num_envs", "int", 16, lo=1, hi=1_024, doc="sub-envs stepped together (memory: ≤ 1024)"),
    Option(
        "reward_scale",
        "float",
        0.01,
        lo=0,
        lo_open=True,
        hi=1e12,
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
    Option("distill_width_factor", "float", 4.0, lo=1, hi=1e6),
    Option("distill_steps", "int", 2_000, lo=0, hi=10**9),
    Option("distill_batch", "int", 256, lo=1, hi=65_536),
    Option(
        "distill_states", "int", 10_000, lo=1, hi=10_000_000, doc="replay states a finished source task keeps"
    ),
    Option("log_every", "int", 1_024, lo=1, hi=10**12, doc="interactions between learning-curve points"),
    Option("plateau_stop", "bool", True, doc="a source task also stops when its curve has plateaued"),
    Option(
        "plateau_window", "int", 10, lo=1, hi=1_000_000, doc="curve points (log_every interactions apart)"
    ),
    Option("plateau_min_delta", "float", 0.05, lo=0, hi=1, doc="the least gain of the best rolling success"),
    Option(
        "plateau_min_interactions", "int", 20_000, lo=0, hi=10**12, doc="no plateau stop before this many"
    ),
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
    Option(
        "repair_failed_sources",
        "bool",
        False,
        doc="a source that missed its threshold is repaired instead of dropped: an easier replacement the "
        "solver proposed (plan.json's `repairs` of the vertex) is trained, then the source is retried once "
        "from its network; its successors get the retry's network, or the replacement's if the retry fails",
    ),
    Option("repairs_per_source", "int", 1, lo=1, hi=10, doc="replacements tried per failed source, at most"),
    Option(
        "budget_by_prediction",
        "bool",
        False,
        doc="the sources' half of the budget is shared in proportion to each one's predicted interactions "
        "(the cost model's median, plan.json's `predicted_interactions`) instead of equally",
    ),
    Option(
        "plateau_min_predicted",
        "float",
        0.0,
        lo=0,
        hi=100,
        doc="no plateau stop before this multiple of the source's predicted interactions (never below "
        "plateau_min_interactions; 0: the fixed minimum alone)",
    ),
)

LEARNERS: dict[str, Learner] = {
    entry.name: entry for entry in (Learner("dqn", _DQN_OPTIONS, "Double DQN (runtime/dqn.py)"),)
}
KNOWN_ALGORITHMS: tuple[str, ...] = tuple(LEARNERS)
DEFAULT_ALGORITHM = "dqn"
