"""The checked model: what the rest of the system consumes once a `.agcl` file has passed every check.

Resolved, typed, span-free and JSON-able (but for `Model.dfa`, the objective's minimal DFA the check built,
which later stages reuse instead of compiling the objective again). Parameters are named by reference strings
`"class.param"`. Every parameter of every class has a value in `Target.initial` (the check passes guarantee
it), integer parameters hold integral floats, and every value lies inside its declared range.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal, get_args

from agcl_dsl.ltlf.dfa import DFA
from agcl_dsl.ltlf.formula import Formula
from agcl_dsl.source import Span

ParamRef = str  # "class.param"
Scalar = float | int | str | bool

CompareOp = Literal[">=", "<=", ">", "<", "==", "!="]
EffectOp = Literal["+=", "-=", "="]

# `curriculum <kind> { … }`; `auto`: the cheapest of none (the target alone), sequence and graph by the cost
# model (solver.auto)
CurriculumKind = Literal["auto", "graph", "sequence"]
CURRICULUM_KINDS: tuple[str, ...] = get_args(CurriculumKind)
# The scale each parameter's similarity is computed on: the value, or log(1 + value) (solver.similarity).
Scale = Literal["linear", "log"]
SCALES: tuple[str, ...] = get_args(Scale)


@dataclass(frozen=True, slots=True)
class Param:
    name: str
    kind: Literal["int", "real"]
    lo: float
    hi: float
    unit: str | None = None


@dataclass(frozen=True, slots=True)
class OClass:
    name: str
    params: tuple[Param, ...]
    distractor: bool = False

    def ref(self, param: str) -> ParamRef:
        return f"{self.name}.{param}"


@dataclass(frozen=True, slots=True)
class Noise:
    """Gaussian noise on the declared ranges: σ = sigma·(hi − lo) when `relative`, else σ = sigma."""

    kind: Literal["gaussian"]
    sigma: float
    relative: bool
    seed: int


@dataclass(frozen=True, slots=True)
class Condition:
    """`param op value`, a precondition of an event or a term of a task pattern."""

    param: ParamRef
    op: CompareOp
    value: float

    def holds(self, config: dict[ParamRef, float]) -> bool:
        v = config[self.param]
        return {
            ">=": v >= self.value,
            "<=": v <= self.value,
            ">": v > self.value,
            "<": v < self.value,
            "==": v == self.value,
            "!=": v != self.value,
        }[self.op]


@dataclass(frozen=True, slots=True)
class Effect:
    param: ParamRef
    op: EffectOp
    value: float

    def apply(self, config: dict[ParamRef, float]) -> None:
        if self.op == "+=":
            config[self.param] += self.value
        elif self.op == "-=":
            config[self.param] -= self.value
        else:
            config[self.param] = self.value


@dataclass(frozen=True, slots=True)
class Proposition:
    """An atomic proposition: true in the step where the environment reports `event`."""

    name: str
    event: str
    requires: tuple[Condition, ...] = ()
    effects: tuple[Effect, ...] = ()


@dataclass(frozen=True, slots=True)
class Target:
    initial: tuple[tuple[ParamRef, float], ...]  # every parameter, sorted by reference
    goal: tuple[tuple[ParamRef, float], ...] | None = None  # an explicit override of the derived goal state

    def initial_dict(self) -> dict[ParamRef, float]:
        return dict(self.initial)


@dataclass(frozen=True, slots=True)
class Environment:
    id: str
    settings: tuple[tuple[str, Scalar], ...] = ()  # sorted by key
    events_per_step: int | None = 1  # None: any number of events per step

    def settings_dict(self) -> dict[str, Scalar]:
        return dict(self.settings)


TaskPattern = tuple[Condition, ...]  # a task matches when every condition holds on its initial state


@dataclass(frozen=True, slots=True)
class Curriculum:
    kind: CurriculumKind
    jump: str = "smooth"
    # or "cost": least predicted interactions of the sources, mean jump ≤ eta; "total": least predicted total
    # of sources and target after transfer (solver.total), mean jump ≤ eta
    minimise: str = "jump"
    scale: Scale = "linear"  # or "log": each parameter's similarity on log(1 + v) (solver.similarity)
    eta: float | None = None
    samples_per_node: int = 25
    candidates_fraction: float | None = None  # None: all candidates
    candidates_seed: int = 0
    max_tasks: int | None = None
    min_tasks: int | None = None
    tasks_per_node: int = 1  # the most source tasks one DFA node may have along a path (a chain)
    require: tuple[TaskPattern, ...] = ()
    forbid: tuple[TaskPattern, ...] = ()
    seed: int = 0


@dataclass(frozen=True, slots=True)
class Threshold:
    metric: Literal["success", "return"]
    value: float
    window: int  # episodes


@dataclass(frozen=True, slots=True)
class Training:
    algorithm: str = "dqn"
    threshold: Threshold = field(default_factory=lambda: Threshold("success", 0.8, 40))
    source_threshold: Threshold = field(default_factory=lambda: Threshold("success", 0.5, 40))
    budget: int = 2_000_000
    source_budget: int | None = None
    seeds: int = 1
    options: tuple[tuple[str, Scalar], ...] = ()  # further algorithm settings, sorted by key
    shaping: str = "none"  # or "dfa_distance": each task learns with its own DFA-distance potential


@dataclass(frozen=True, slots=True)
class CompiledObjective:
    """`dfa` is `to_dfa(objective, atoms)`."""

    objective: Formula
    atoms: tuple[str, ...]
    dfa: DFA


@dataclass(frozen=True, slots=True)
class Model:
    name: str
    description: str
    source_file: str
    source_sha256: str
    classes: tuple[OClass, ...]
    propositions: tuple[Proposition, ...]
    objective: Formula
    target: Target
    environment: Environment
    curriculum: Curriculum
    training: Training
    noise: Noise | None = None
    # Where the parts of the model were written, for diagnostics raised after checking (e.g. by the solver).
    # Keys: "task", "objective", "objective.formula", "target", "environment", "curriculum", "training",
    # "oomdp", "curriculum.<setting>", "training.<setting>", "proposition.<name>", "class.<name>".
    spans: tuple[tuple[str, Span], ...] = ()
    # The front end's compiled objective (None on a model built by hand); read it through `dfa`. Not
    # compared: it follows from the rest.
    compiled_objective: CompiledObjective | None = field(default=None, compare=False, repr=False)

    @property
    def dfa(self) -> DFA | None:
        """The minimal DFA of `objective` over the propositions in declaration order, as the check built
        it; None when there is none, or when it no longer fits (a `dataclasses.replace` of the objective or
        the propositions)."""
        c = self.compiled_objective
        if c is None or c.atoms != tuple(p.name for p in self.propositions):
            return None
        return c.dfa if c.objective is self.objective or c.objective == self.objective else None

    def span(self, key: str) -> Span | None:
        for k, s in self.spans:
            if k == key:
                return s
        for k, s in self.spans:
            if k == key.partition(".")[0]:
                return s
        return None

    def param(self, ref: ParamRef) -> Param:
        cls, _, name = ref.partition(".")
        for c in self.classes:
            if c.name == cls:
                for p in c.params:
                    if p.name == name:
                        return p
        raise KeyError(ref)

    def params(self) -> tuple[tuple[ParamRef, Param, OClass], ...]:
        """Every parameter with its reference and class, in declaration order."""
        return tuple((c.ref(p.name), p, c) for c in self.classes for p in c.params)

    def executes(self, state: dict[ParamRef, float], events: Sequence[str]) -> bool:
        """Runs the propositions' events in order on `state` (updated in place): each event's `requires`
        must hold before it and its effects must keep every value inside the declared range."""
        for name in events:
            prop = self.proposition(name)
            if not all(c.holds(state) for c in prop.requires):
                return False
            for e in prop.effects:
                e.apply(state)
                p = self.param(e.param)
                if not p.lo <= state[e.param] <= p.hi:
                    return False
        return True

    def proposition(self, name: str) -> Proposition:
        for p in self.propositions:
            if p.name == name:
                return p
        raise KeyError(name)
