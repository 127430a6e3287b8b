"""results.json's typed models: every field of the document `agcl run` writes, its type and bounds, once.

`runtime.results.build_results` builds these frozen dataclasses; `agcl_dsl.typedjson` writes them
(`runtime.results_io`), reads them back strictly and describes them as the JSON Schema
(`runtime.results_schema`), as `agcl_dsl.plan.models` does for plan.json. Field names are the JSON keys.
Parts the run already holds as dataclasses are those classes: `dqn` is the run's `DQNConfig` (its own
`__post_init__` checks each option's type and range when read back), the thresholds are the plan's
`PlanThreshold`, a task's `sources` are `runtime.train.SourceUse`. A task's row is `runtime.train.TaskResult`
without its learning curve (curves.csv holds that), plus where it sits in the run (`stage`, `offset`) and what
became of its network (`handoff`); `TaskRow.of` takes every field the result has, so a field added to one
and not the other fails the first run that writes results.json.

What a type cannot state (the tasks' offsets adding up, the target being the last task, `censored` being
`not reached`) is true by construction in `build_results` and not checked on reading.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Annotated, Literal

from agcl_dsl.plan import PlanThreshold
from agcl_dsl.typedjson import Doc, Pattern, Range, optional
from runtime.dqn import DQNConfig
from runtime.kernels import Platform
from runtime.repair import RepairRecord
from runtime.stopping import StopReason
from runtime.train import InitKind, SourceUse, TaskResult

RESULTS_VERSION = "agcl-results/1"  # the `schema` field's one value (its Literal below)

Count = Annotated[int, Range(minimum=0)]
Seconds = Annotated[float, Range(minimum=0)]
Rate = Annotated[float, Range(0, 1)]
Sha256 = Annotated[str, Pattern(r"^[0-9a-f]{64}$")]
Handoff = Literal["transferred", "dropped", "replaced"]


@dataclass(frozen=True, slots=True)
class ResultsPlan:
    """The plan the run trained: its task, the curriculum kind ("scratch" for `--scratch`) and hashes."""

    task_name: str
    kind: Literal["graph", "sequence", "scratch"]
    plan_sha256: Annotated[Sha256, Doc("of plan.json's bytes")]
    source_file: str
    source_sha256: str


@dataclass(frozen=True, slots=True)
class RunInfo:
    """How `agcl run` was invoked, and the tasks it loaded from checkpoints instead of training them."""

    seed: int
    budget: Count
    scratch: bool
    executor: Literal["local", "ray"]
    workers: Annotated[int, Range(minimum=1)]
    resumed: Annotated[
        tuple[str, ...], Doc("vertices loaded from checkpoints, not trained in this invocation")
    ]


@dataclass(frozen=True, slots=True)
class TaskRow:
    """One task of the run, in stage order."""

    vertex_id: str
    is_target: bool
    interactions: Count
    episodes: Count
    updates: Count
    wall_time_s: Seconds
    final_success: Rate
    final_return: float
    reached_threshold: bool
    threshold_interactions: Annotated[
        Count | None, Doc("this task's interactions when its threshold first held; null if it never did")
    ]
    budget: Count
    seed: Count
    transferred: bool
    distilled: Annotated[
        bool, Doc("the trained network was distilled before being handed on (distill_width_factor)")
    ]
    stop_reason: Annotated[
        StopReason,
        Doc(
            "why training stopped: the threshold held, the curve plateaued below it (source tasks), "
            "or the budget ran out"
        ),
    ]
    init: Annotated[
        InitKind,
        Doc(
            "the initial network: fresh, the sources' Σβ·Q as is, or Σβ·Q distilled to the base width "
            "before training"
        ),
    ]
    sources: Annotated[
        tuple[SourceUse, ...], Doc("the in-edges and the weight each source entered Σβ·Q with")
    ]
    distill_wall_time_s: Annotated[
        Seconds, Doc("seconds of the distillation before training (no env interactions; part of wall_time_s)")
    ]
    relabelled_episodes: Annotated[
        Count, Doc("failed episodes also stored relabelled with their last achieved goal (option hindsight)")
    ]
    stage: Count
    offset: Annotated[Count, Doc("interactions of the tasks before this one, laid end to end in stage order")]
    handoff: Annotated[
        Handoff | None,
        Doc(
            "transferred into a successor's initial network, dropped from it (missed its threshold), or "
            "replaced (a repair's network went on in its place: results.json's `repairs`); null without "
            "successors"
        ),
    ]

    @classmethod
    def of(cls, result: TaskResult, stage: int, offset: int, handoff: Handoff | None) -> TaskRow:
        """The row of a task's result: all its fields but the curve."""
        kept = {f.name: getattr(result, f.name) for f in fields(result) if f.name != "curve"}
        return cls(**kept, stage=stage, offset=offset, handoff=handoff)


@dataclass(frozen=True, slots=True)
class TargetOutcome:
    """The target task's time-to-threshold."""

    vertex_id: str
    reached: bool
    censored: Annotated[bool, Doc("the threshold never held within the budget: time_to_threshold is a bound")]
    time_to_threshold: Annotated[
        Count,
        Doc(
            "curriculum interactions + target interactions until the threshold held; when censored, all "
            "interactions spent (a lower bound)"
        ),
    ]
    target_interactions: Count
    final_success: Rate


@dataclass(frozen=True, slots=True)
class Results:
    """What `agcl run` measured: the plan and run, the DQN settings, every task, and the target's outcome."""

    schema: Literal["agcl-results/1"]
    plan: ResultsPlan
    run: RunInfo
    dqn: DQNConfig
    threshold: PlanThreshold
    source_threshold: PlanThreshold
    stages: Annotated[tuple[tuple[str, ...], ...], Doc("the vertex ids trained, stage by stage")]
    tasks: tuple[TaskRow, ...]
    curriculum_interactions: Annotated[Count, Doc("interactions of all source tasks")]
    target: TargetOutcome
    total_interactions: Count
    wall_time_s: Seconds
    platform: Annotated[Platform, Doc("the machine, library versions and numeric kernels the run trained on")]
    repairs: Annotated[
        tuple[RepairRecord, ...],
        Doc(
            "every repair of a source that missed its threshold (`repair_failed_sources`), with its reason; "
            "the repair tasks are rows of `tasks` too (absent when there were none)"
        ),
    ] = optional(())
