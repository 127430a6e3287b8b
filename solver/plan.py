"""The plan: everything `agcl run` needs, and nothing it must recompute. Dataclasses and (de)serialisation.

`dump_plan` writes canonical JSON (sorted keys, fixed float formatting), so the same input and seed give the
same bytes. `load_plan` validates against the versioned JSON Schema before building the dataclasses and raises
`PlanError` naming the failing JSON path.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from agcl_dsl.ltlf.dfa import DFA

PLAN_VERSION = "agcl-plan/1"

Assignment = tuple[tuple[str, float], ...]  # ("class.param", value), sorted by reference


class PlanError(Exception):
    """A plan.json that cannot be used: unreadable, not JSON, or not matching the schema."""

    def __init__(self, message: str, path: str = "$"):
        super().__init__(f"{path}: {message}")
        self.path = path
        self.message = message


@dataclass(frozen=True, slots=True)
class PlanClass:
    name: str
    distractor: bool
    params: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class PlanProposition:
    name: str
    event: str


@dataclass(frozen=True, slots=True)
class PlanEnvironment:
    id: str
    settings: tuple[tuple[str, Any], ...]
    events_per_step: int | None

    def settings_dict(self) -> dict[str, Any]:
        return dict(self.settings)


@dataclass(frozen=True, slots=True)
class Vertex:
    """One task of the curriculum. The target vertex has id "target"."""

    id: str
    initial: Assignment  # OOMDP initial state
    goal: Assignment  # OOMDP goal state (derived by applying effects along `path`)
    dfa_node: int  # the DFA node this task must reach
    accepting: tuple[int, ...]  # accepting nodes of the objective restricted to this task
    path: tuple[int, ...]  # the DFA trace path prefix ω0 … dfa_node this task was derived from
    sim_t: float
    sim_g: float
    is_target: bool

    def initial_dict(self) -> dict[str, float]:
        return dict(self.initial)


@dataclass(frozen=True, slots=True)
class PlanEdge:
    src: str
    dst: str
    jump: float
    beta: float  # transfer weight; the betas of the edges into one vertex sum to 1


@dataclass(frozen=True, slots=True)
class PlanCurriculum:
    kind: str  # "graph" | "sequence"
    jump: str
    eta: float | None
    vertices: tuple[Vertex, ...]
    edges: tuple[PlanEdge, ...]
    stages: tuple[tuple[str, ...], ...]  # topological stages; the last is ("target",)

    def vertex(self, vid: str) -> Vertex:
        for v in self.vertices:
            if v.id == vid:
                return v
        raise KeyError(vid)

    def in_edges(self, vid: str) -> tuple[PlanEdge, ...]:
        return tuple(e for e in self.edges if e.dst == vid)


@dataclass(frozen=True, slots=True)
class PlanThreshold:
    metric: str  # "success" | "return"
    value: float
    window: int


@dataclass(frozen=True, slots=True)
class PlanTraining:
    algorithm: str
    threshold: PlanThreshold
    source_threshold: PlanThreshold
    budget: int
    source_budget: int | None
    seeds: int
    options: tuple[tuple[str, Any], ...]


@dataclass(frozen=True, slots=True)
class SolverInfo:
    backend: str
    status: str
    objective: float
    candidates: str  # the number of candidates considered, as a decimal string (may exceed 2^64)
    pruned: str
    time_s: float | None  # None unless asked for: wall time would break byte-identical plans


@dataclass(frozen=True, slots=True)
class Plan:
    version: str
    task_name: str
    description: str
    source_file: str
    source_sha256: str
    seed: int
    objective: str  # the objective, printed in .agcl syntax
    classes: tuple[PlanClass, ...]
    propositions: tuple[PlanProposition, ...]
    dfa: DFA
    environment: PlanEnvironment
    observe_dfa_state: bool  # whether observations carry a one-hot of the DFA state
    curriculum: PlanCurriculum
    training: PlanTraining
    solver: SolverInfo


def plan_to_json(plan: Plan) -> dict[str, Any]:
    raise NotImplementedError  # solver issue: written with the schema


def plan_from_json(data: Mapping[str, Any]) -> Plan:
    raise NotImplementedError  # solver issue: written with the schema


def dump_plan(plan: Plan, path: Path) -> None:
    raise NotImplementedError  # solver issue: atomic, canonical write


def load_plan(path: Path) -> Plan:
    raise NotImplementedError  # solver issue: schema-validated read
