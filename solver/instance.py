"""The search instance: what the curriculum search works on, independent of the `.agcl` front end.

`solver.tasks` builds an `Instance` from a checked model and its DFA; tests build them directly. A *slot* is
one source-task family: a DFA node together with the OOMDP configurations from which one event prefix reaching
that node is executable. Because every precondition and every effect bound involves one parameter, that set
is a product of per-parameter value sets (`Slot.domains`); the goal state of a configuration x is `x` with the
prefix's net effects applied (`Slot.goal`: per parameter either a constant or a shift). A trace path is a
sequence of slots followed by the target task. A candidate ψ picks one configuration per slot of one path; it
has len(slots) + 1 tasks (the last is the target). With `tasks_per_node = K` a path may give each node a chain
of up to K consecutive slots (`Slot.copy`): the same DFA node and prefix, configurations chosen freely; each
choice of chain lengths is a path of its own, so every algorithm sees an ordinary instance. `require` /
`forbid` task patterns apply to source tasks only.

A parameter's domain is a sorted tuple of its values, or, for an integer range of more than the value limit
(`VALUE_LIMIT`, `agclc compile --value-limit N`), an `IntRange`: the interval and its `!=` exclusions, never
listed. Algorithms that must list values refuse an `IntRange` with a `LimitExceeded` naming the limit, counted
before any value is listed (`listed`); the MILP encodes one as an integer variable (`solver.formulate`).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from itertools import product
from typing import Literal

VALUE_LIMIT = 64  # listed values per (slot, parameter); a wider integer range is an `IntRange`
WORK_LIMIT = 4_000_000  # entries of one table an algorithm builds (a pair table, a product of domains)


class LimitExceeded(ValueError):
    """Work beyond a stated limit, refused before it is done: `setting` is the model key whose construct needs
    it (its span is reported), `hint` names what raises the limit or avoids the work."""

    def __init__(self, message: str, setting: str = "oomdp", hint: str = ""):
        super().__init__(message)
        self.setting = setting
        self.hint = hint


@dataclass(frozen=True, slots=True)
class IntRange(Sequence[float]):
    """The integers lo … hi (as floats, like listed values) minus `excluded`, a sequence never listed whole:
    len, indexing, `index` and membership are arithmetic."""

    lo: int
    hi: int
    excluded: tuple[int, ...] = ()  # sorted, each inside [lo, hi]

    @staticmethod
    def of(lo: int, hi: int, excluded=()) -> IntRange:
        return IntRange(
            lo, hi, tuple(sorted({int(e) for e in excluded if lo <= e <= hi and float(e).is_integer()}))
        )

    def __len__(self) -> int:
        return max(0, self.hi - self.lo + 1 - len(self.excluded))

    def __getitem__(self, i):  # type: ignore[override]
        if isinstance(i, slice):
            raise TypeError("an IntRange is not sliced (it is never listed)")
        n = len(self)
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError(i)
        v = self.lo + i  # the i-th kept value: step over each exclusion at or below it
        for e in self.excluded:
            if e <= v:
                v += 1
            else:
                break
        return float(v)

    def __iter__(self) -> Iterator[float]:
        bad = set(self.excluded)
        return (float(v) for v in range(self.lo, self.hi + 1) if v not in bad)

    def __contains__(self, x: object) -> bool:
        if not isinstance(x, int | float) or not float(x).is_integer():
            return False
        return self.lo <= x <= self.hi and int(x) not in self.excluded

    def index(self, x, start=0, stop=None) -> int:  # type: ignore[override]
        if x not in self:
            raise ValueError(f"{x} is not in the range")
        return int(x) - self.lo - bisect.bisect_left(self.excluded, int(x))


Domain = tuple[float, ...] | IntRange


def int_domain(lo: float, hi: float, excluded=(), limit: int = VALUE_LIMIT) -> Domain:
    """The integers in [lo, hi] minus `excluded`: listed when there are at most `limit`, else an `IntRange`
    (decided before any value is listed)."""
    a, b = int(math.ceil(lo)), int(math.floor(hi))
    if b - a + 1 > limit:
        return IntRange.of(a, b, excluded)
    bad = set(excluded)
    return tuple(float(v) for v in range(a, b + 1) if v not in bad)


def listed(domain: Sequence[float], what: str) -> tuple[float, ...]:
    """The values of a domain; an `IntRange` is refused (`what`: the algorithm that would list it)."""
    if isinstance(domain, IntRange):
        raise LimitExceeded(
            f"{what} lists every value; an integer range of {len(domain):,} values is over the value limit",
            "oomdp",
            "narrow the range, or raise the limit with `agclc compile --value-limit N`",
        )
    return tuple(domain)


Config = tuple[float, ...]  # one value per parameter, in `Instance.params` order
# a task pattern: (parameter index, op, value) conditions; it matches when every condition holds
Pattern = tuple[tuple[int, str, float], ...]

_OPS = {
    ">=": lambda a, b: a >= b,
    "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b,
    "<": lambda a, b: a < b,
    "==": lambda a, b: a == b,
    "!=": lambda a, b: a != b,
}


def condition_holds(op: str, value: float, x: float) -> bool:
    return _OPS[op](x, value)


def matches(pattern: Pattern, config: Config) -> bool:
    return all(condition_holds(op, v, config[j]) for j, op, v in pattern)


@dataclass(frozen=True, slots=True)
class ParamSpec:
    ref: str  # "class.param"
    kind: Literal["int", "real"]
    lo: float  # the range the search uses (the declared range, perturbed when the model asks for noise)
    hi: float
    target: float  # the target's initial value
    goal_target: float  # the target's goal value
    cost: tuple[float, float] = (0.0, 1.0)  # (coef, power): predicted interactions coef·v^power (solver.cost)
    # the scale its similarity is computed on: "linear" (v) or "log" (log(1 + v); solver.similarity.SCALES)
    scale: str = "linear"


@dataclass(frozen=True, slots=True)
class GoalOp:
    """How one parameter's goal value follows from its initial x: `value` if `is_set`, else x + value."""

    is_set: bool
    value: float

    def apply(self, x: float) -> float:
        return self.value if self.is_set else x + self.value


@dataclass(frozen=True, slots=True)
class Slot:
    node: int  # the DFA node the task must reach
    prefix: tuple[int, ...]  # the DFA path ω0 … node it was first derived from
    events: tuple[str, ...]  # the propositions along that prefix, in order
    domains: tuple[Domain, ...]  # allowed initial values per parameter, sorted, non-empty
    goal: tuple[GoalOp, ...]
    # per parameter: True when its domain is the whole interval [domains[j][0], domains[j][-1]] (exact
    # optimisation of a real parameter) rather than the listed values; () means every domain is listed
    continuous: tuple[bool, ...] = ()
    # its place in its node's chain (`tasks_per_node`): 0 for the first (and only, by default) task; a copy
    # c ≥ 1 has the same node, prefix, domains and goal as copy 0 and is chosen independently
    copy: int = 0

    def is_continuous(self) -> bool:
        return any(self.continuous)

    def is_wide(self) -> bool:
        """Whether some domain is an unlisted `IntRange`."""
        return any(isinstance(d, IntRange) for d in self.domains)

    def size(self) -> int:
        if self.is_continuous():
            raise ValueError("a slot with a continuous parameter has uncountably many configurations")
        return math.prod(len(d) for d in self.domains)

    def configs(self) -> Iterator[Config]:
        """Every configuration, in lexicographic order."""
        return product(*self.domains)

    def goal_of(self, config: Config) -> Config:
        return tuple(op.apply(v) for op, v in zip(self.goal, config, strict=True))

    def minimal(self) -> Config:
        return tuple(d[0] for d in self.domains)


@dataclass(frozen=True, slots=True)
class PathSpec:
    nodes: tuple[int, ...]  # DFA nodes ω0 … ω_f
    events: tuple[str, ...]  # the proposition(s) taking each edge, joined by "+" ("" for the empty letter)
    # slot indices: for each node after the initial one, nodes[1:] (accepting included), its chain of 1 to
    # `tasks_per_node` slots (copies 0, 1, … of one slot); one slot per node by default
    slots: tuple[int, ...]

    @property
    def num_tasks(self) -> int:
        return len(self.slots) + 1


@dataclass(frozen=True, slots=True)
class Instance:
    params: tuple[ParamSpec, ...]
    slots: tuple[Slot, ...]
    paths: tuple[PathSpec, ...]
    target_initial: Config
    target_goal: Config
    accepting: tuple[int, ...]  # the DFA's accepting nodes (the target's task)
    require: tuple[Pattern, ...] = ()  # each matched by at least one source task of the curriculum
    forbid: tuple[Pattern, ...] = ()  # matched by no source task
    steps: tuple[int, ...] = ()  # per DFA node, its fewest transitions from the initial node (−1: unreached)

    def node_steps(self) -> dict[int, int]:
        """`steps` as the cost model's `Shape.steps` (the nodes reached)."""
        return {n: k for n, k in enumerate(self.steps) if k >= 0}

    def admissible(self, configs: Sequence[Config]) -> bool:
        """Whether a set of source-task configurations honours `require` and `forbid`."""
        if any(matches(f, c) for f in self.forbid for c in configs):
            return False
        return all(any(matches(r, c) for c in configs) for r in self.require)

    def is_continuous(self) -> bool:
        return any(s.is_continuous() for s in self.slots)

    def is_wide(self) -> bool:
        return any(s.is_wide() for s in self.slots)

    def path_candidates(self, path: PathSpec) -> int:
        return math.prod(self.slots[s].size() for s in path.slots)

    def num_candidates(self) -> int:
        """|Ψ|: the exact number of sequence candidates over all trace paths (a Python integer)."""
        return sum(self.path_candidates(p) for p in self.paths)
