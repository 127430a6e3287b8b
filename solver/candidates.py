"""What every curriculum search shares about candidates: the tie-break, task identity and the merged η-DAG.

Tie-break of an argmin (`solver.exhaustive`, `solver.dag`, `solver.intervals`, `solver.search`): scores within
`TIE_TOL` of the best are equal; among them the lowest path index wins, then the lexicographically smallest
sequence of configurations (tasks in path order, parameters in reference order). A task is identified by
`TaskKey` = (DFA node, initial configuration, goal configuration); equal tasks of different candidates become
one vertex when the candidates are merged (`MergedDag`). The target's key uses node −1.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Generic, TypeVar

from solver.instance import Config, Instance

TIE_TOL = 1e-9

TaskKey = tuple[int, Config, Config]
DagEdge = tuple[TaskKey, TaskKey]


T = TypeVar("T")


class Lowest(Generic[T]):
    """The running argmin of the tie-break above over items offered in path order: the first item within
    `TIE_TOL` of the lowest score wins, and `tie` records that some other item scored within `TIE_TOL` of
    the best so far. The one loop `solver.dag`, `solver.intervals` and `solver.search` choose a path with."""

    __slots__ = ("item", "score", "tie")

    def __init__(self) -> None:
        self.score: float | None = None
        self.item: T | None = None
        self.tie = False

    def offer(self, score: float, item: T) -> None:
        if self.score is not None and abs(score - self.score) <= TIE_TOL:
            self.tie = True
        if self.score is None or score < self.score - TIE_TOL:
            self.score, self.item = score, item


@dataclass(frozen=True, slots=True)
class MergedDag:
    vertices: frozenset[TaskKey]
    edges: frozenset[DagEdge]
    kept: int  # |T'|: the candidates with mean jump ≤ η


def target_key(instance: Instance) -> TaskKey:
    return (-1, instance.target_initial, instance.target_goal)


def task_keys(instance: Instance, path: int, configs: tuple[Config, ...]) -> tuple[TaskKey, ...]:
    slots = instance.paths[path].slots
    keys = [
        (instance.slots[s].node, c, instance.slots[s].goal_of(c)) for s, c in zip(slots, configs, strict=True)
    ]
    return (*keys, target_key(instance))
