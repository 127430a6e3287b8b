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
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from itertools import product
from typing import Literal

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
    domains: tuple[tuple[float, ...], ...]  # allowed initial values per parameter, sorted, non-empty
    goal: tuple[GoalOp, ...]
    # per parameter: True when its domain is the whole interval [domains[j][0], domains[j][-1]] (exact
    # optimisation of a real parameter) rather than the listed values; () means every domain is listed
    continuous: tuple[bool, ...] = ()
    # its place in its node's chain (`tasks_per_node`): 0 for the first (and only, by default) task; a copy
    # c ≥ 1 has the same node, prefix, domains and goal as copy 0 and is chosen independently
    copy: int = 0

    def is_continuous(self) -> bool:
        return any(self.continuous)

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

    def admissible(self, configs: Sequence[Config]) -> bool:
        """Whether a set of source-task configurations honours `require` and `forbid`."""
        if any(matches(f, c) for f in self.forbid for c in configs):
            return False
        return all(any(matches(r, c) for c in configs) for r in self.require)

    def is_continuous(self) -> bool:
        return any(s.is_continuous() for s in self.slots)

    def path_candidates(self, path: PathSpec) -> int:
        return math.prod(self.slots[s].size() for s in path.slots)

    def num_candidates(self) -> int:
        """|Ψ|: the exact number of sequence candidates over all trace paths (a Python integer)."""
        return sum(self.path_candidates(p) for p in self.paths)
