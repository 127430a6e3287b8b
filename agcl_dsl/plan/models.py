"""The plan's typed models: every field of plan.json, its type and its bounds, stated once.

These frozen dataclasses are the plan contract between `agclc compile` (which builds them) and `agcl run`
(which reads them). Their type hints and `Annotated` constraints are all `agcl_dsl.typedjson` needs to write
them (`agcl_dsl.plan.io`), read them strictly and describe them as a JSON Schema (`agcl_dsl.plan.schema`).
What a type cannot state (ids unique and known, acyclic, β summing to 1, DFA indices in range, ...) is
`agcl_dsl.plan.integrity`'s. Field names are the JSON keys; mappings are kept as key-sorted item tuples.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Annotated, Literal

from agcl_dsl.learners import KNOWN_ALGORITHMS
from agcl_dsl.ltlf.dfa import DFA
from agcl_dsl.model import Scale
from agcl_dsl.typedjson import AS_OBJECT, Doc, MinItems, OneOf, Pattern, Range, optional

if TYPE_CHECKING:
    from agcl_dsl.model import Model

PLAN_VERSION = "agcl-plan/1"  # the `version` field's one value (its Literal below)

# "class.param": a parameter of a declared class (agcl_dsl.integrity checks that it is declared)
ParamRef = Annotated[str, Pattern(r"^[A-Za-z_][A-Za-z0-9_]*\.[A-Za-z_][A-Za-z0-9_]*$")]
Assignment = Annotated[tuple[tuple[ParamRef, float], ...], AS_OBJECT]  # ("class.param", value), sorted
Scalar = bool | int | float | str
Settings = Annotated[tuple[tuple[str, Scalar], ...], AS_OBJECT]  # name → value, sorted by name
VertexId = Annotated[
    str,
    Pattern(r"^[A-Za-z0-9_-][A-Za-z0-9_.-]{0,99}$"),
    Doc("also a file name (DIR/checkpoints/<id>.pt): no leading dot, at most 100 characters"),
]
DfaState = Annotated[int, Range(minimum=0)]
Budget = Annotated[int, Range(1, 10**12)]
DecimalCount = Annotated[str, Pattern(r"^[0-9]+$")]


@dataclass(frozen=True, slots=True)
class PlanClass:
    """An OOMDP class: its parameters, and whether it is a distractor."""

    name: str
    distractor: bool
    params: tuple[str, ...]


def plan_classes(model: Model) -> tuple[PlanClass, ...]:
    """The plan's classes of a front-end model, in declaration order: name, distractor flag, parameter
    names (the one conversion from `agcl_dsl.model` to the contract's classes)."""
    return tuple(PlanClass(c.name, c.distractor, tuple(p.name for p in c.params)) for c in model.classes)


@dataclass(frozen=True, slots=True)
class PlanProposition:
    """A proposition of the objective and the environment event it is true on."""

    name: str
    event: str


@dataclass(frozen=True, slots=True)
class PlanEnvironment:
    """The environment binding: a registered env id and its settings."""

    id: str
    settings: Settings
    events_per_step: Annotated[
        Annotated[int, Range(minimum=1)] | None,
        Doc("the most events one step may carry, at least 1 (null: any number)"),
    ]

    def settings_dict(self) -> dict[str, Scalar]:
        return dict(self.settings)


@dataclass(frozen=True, slots=True)
class PlanRepair:
    """An easier task for a source's slot, proposed by the solver (`solver.repair`) for the runtime to train
    when the source misses its threshold (the learner option `repair_failed_sources`): the same DFA node
    and accepting set, another initial state."""

    kind: Annotated[
        Literal["between", "smaller_world"],
        Doc(
            "between: each parameter halfway from the task's predecessor's value to its own; smaller_world: "
            "the task's world side shrunk by a factor, never below the predecessor's"
        ),
    ]
    initial: Annotated[Assignment, Doc("the replacement's OOMDP initial state")]
    goal: Annotated[Assignment, Doc("its OOMDP goal state (the slot's effects applied)")]


@dataclass(frozen=True, slots=True)
class Vertex:
    """One task of the curriculum. The target vertex has id "target"."""

    id: VertexId
    initial: Annotated[Assignment, Doc("the OOMDP initial state")]
    goal: Annotated[Assignment, Doc("the OOMDP goal state (effects applied along `path`)")]
    dfa_node: Annotated[DfaState, Doc("the DFA node this task must reach")]
    accepting: Annotated[
        tuple[DfaState, ...], MinItems(1), Doc("accepting nodes of the objective restricted to this task")
    ]
    path: Annotated[
        tuple[DfaState, ...], MinItems(1), Doc("the DFA trace path prefix this task was derived from")
    ]
    sim_t: float
    sim_g: float
    is_target: bool
    repairs: Annotated[
        tuple[PlanRepair, ...],
        Doc(
            "easier replacements for this source task, easiest first; written when the plan's training "
            "options ask for repair (`repair_failed_sources`)"
        ),
    ] = optional(())
    predicted_interactions: Annotated[
        Annotated[int, Range(minimum=1)] | None,
        Doc(
            "the cost model's median of the interactions this source spends; written when the training "
            "options use it (`budget_by_prediction`, `plateau_min_predicted`)"
        ),
    ] = optional(None)

    def initial_dict(self) -> dict[str, float]:
        return dict(self.initial)


@dataclass(frozen=True, slots=True)
class PlanEdge:
    """A transfer edge; the β of the edges into one vertex sum to 1."""

    src: str
    dst: str
    jump: float
    beta: Annotated[float, Range(0, 1)]


@dataclass(frozen=True, slots=True)
class PlanCurriculum:
    """The curriculum DAG, and its stages: a topological order whose last stage is ["target"]."""

    kind: Literal["graph", "sequence"]
    jump: str
    eta: float | None
    vertices: Annotated[tuple[Vertex, ...], MinItems(1)]
    edges: tuple[PlanEdge, ...]
    stages: Annotated[tuple[Annotated[tuple[str, ...], MinItems(1)], ...], MinItems(1)]
    scale: Annotated[
        Scale,
        Doc("the scale of every parameter's similarity: the value, or log(1 + value); absent when linear"),
    ] = optional("linear")

    def vertex(self, vid: str) -> Vertex:
        for v in self.vertices:
            if v.id == vid:
                return v
        raise KeyError(vid)

    def in_edges(self, vid: str) -> tuple[PlanEdge, ...]:
        return tuple(e for e in self.edges if e.dst == vid)


@dataclass(frozen=True, slots=True)
class PlanThreshold:
    """When a task counts as learnt: the rolling metric over `window` episodes reaches `value`."""

    metric: Literal["success", "return"]
    value: float
    window: Annotated[int, Range(1, 1_000_000)]


@dataclass(frozen=True, slots=True)
class PlanTraining:
    algorithm: Annotated[str, OneOf(KNOWN_ALGORITHMS)]
    threshold: PlanThreshold
    source_threshold: PlanThreshold
    budget: Budget
    source_budget: Budget | None
    seeds: Annotated[int, Range(1, 10_000)]
    options: Settings
    shaping: Annotated[
        Literal["none", "dfa_distance"],
        Doc(
            "reward shaping of every task: none, or the potential of the task's own DFA distance to its"
            " accepting nodes (runtime/shaping.py); absent when none"
        ),
    ] = optional("none")


@dataclass(frozen=True, slots=True)
class PlanStrategy:
    """One strategy `curriculum auto` weighed: its predicted total interactions (the cost model's log-normal:
    mean, median and the 16th–84th percentile band)."""

    strategy: Annotated[Literal["none", "sequence", "graph"], Doc("none: the target alone")]
    shaping: Literal["none", "dfa_distance"]
    source_tasks: Annotated[int, Range(minimum=0)]
    mean: Annotated[float, Range(minimum=0)]
    median: Annotated[float, Range(minimum=0)]
    low: Annotated[float, Range(minimum=0)]
    high: Annotated[float, Range(minimum=0)]


@dataclass(frozen=True, slots=True)
class PlanAuto:
    """What `curriculum auto` chose and why: every strategy it weighed, the least predicted mean first."""

    strategy: Literal["none", "sequence", "graph"]
    shaping: Literal["none", "dfa_distance"]
    reason: str
    candidates: Annotated[tuple[PlanStrategy, ...], MinItems(1)]
    unavailable: Annotated[
        Settings, Doc("strategies that could not be compiled, with the reason (e.g. η admits nothing)")
    ] = optional(())


@dataclass(frozen=True, slots=True)
class SolverInfo:
    """How the solver found the curriculum."""

    backend: str
    status: str
    objective: float
    candidates: Annotated[
        str,
        Pattern(r"^([0-9]+|inf)$"),
        Doc("candidates considered, a decimal integer; inf when real parameters are optimised exactly"),
    ]
    pruned: DecimalCount
    time_s: Annotated[
        Annotated[float, Range(minimum=0)] | None,
        Doc("null unless asked for: wall time would break byte-identical plans"),
    ]


@dataclass(frozen=True, slots=True)
class Plan:
    """Everything `agcl run` needs: the task, its DFA, the environment binding, the curriculum DAG and
    training settings."""

    version: Literal["agcl-plan/1"]
    task_name: str
    description: str
    source_file: str
    source_sha256: Annotated[str, Pattern(r"^[0-9a-f]{64}$")]
    seed: int
    objective: Annotated[str, Doc("the objective, printed in .agcl syntax")]
    classes: tuple[PlanClass, ...]
    propositions: tuple[PlanProposition, ...]
    dfa: DFA
    environment: PlanEnvironment
    observe_dfa_state: Annotated[bool, Doc("whether observations carry a one-hot of the DFA state")]
    curriculum: PlanCurriculum
    training: PlanTraining
    solver: SolverInfo
    auto: Annotated[
        PlanAuto | None, Doc("`curriculum auto`: the strategy chosen and every prediction; absent otherwise")
    ] = optional(None)
