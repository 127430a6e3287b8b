"""Repair instead of drop: what the executor does with a source task that missed its threshold when the
learner option `repair_failed_sources` is on, and the record each repair leaves in results.json.

The easier tasks are the solver's (`solver.repair`, written into plan.json as each source vertex's `repairs`,
easiest first); the runtime never computes one. For a source S that missed its threshold (stopped on a plateau
or at its budget) with a final success below `failed_source_floor` — the source the floor rule of
`drop_failed_sources` would drop; `failed_source_floor = 1` repairs every one that missed —, attempt k = 1 …
`repairs_per_source` trains the k-th replacement R_k (task id "S.repair<k>": S's spec with the replacement's
initial state, S's initial network, S's budget, the source threshold); when R_k reaches it, S is retried once
("S.retry<k>", S's own task, from R_k's network, the same budget), and S's successors get the retry's network
if it reached the threshold, else R_k's: the slot is then done. A replacement that misses its threshold leads
to the next attempt; when none is left, S's successors get S's own network, as without repair (and the floor
rule of `drop_failed_sources` applies to it). Every task trained so is paid: its interactions count in the
run's total like any source's. A source with no replacement in the plan gets a record saying so and is handed
on as it is. A repair task's seed is derived from (run seed, its task id) like every task's.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Annotated, Literal

from agcl_dsl.plan import Assignment, PlanRepair, PlanThreshold
from agcl_dsl.typedjson import Doc
from runtime.train import TaskResult, TaskSpec

RepairKind = Literal["between", "smaller_world"]


@dataclass(frozen=True, slots=True)
class RepairRecord:
    """One repair attempt of a source that missed its threshold (or the note that none was possible)."""

    vertex_id: Annotated[str, Doc("the source task that missed its threshold")]
    attempt: Annotated[int, Doc("1, 2, …: the replacement tried (its index in the vertex's `repairs`, + 1)")]
    reason: Annotated[str, Doc("why it was repaired: how the source stopped, and its final metric")]
    kind: Annotated[RepairKind | None, Doc("the replacement's kind; null when the plan proposes none")]
    replacement: Annotated[str | None, Doc("the replacement's task id (S.repair<k>); null without one")]
    initial: Annotated[Assignment, Doc("the replacement's initial state (empty without one)")]
    replacement_reached: Annotated[bool, Doc("the replacement reached the source threshold")]
    retry: Annotated[str | None, Doc("the retry's task id (S.retry<k>); null when it did not run")]
    retry_reached: Annotated[bool, Doc("the retry reached the source threshold")]
    handed_on: Annotated[str, Doc("the task whose network S's successors got")]


def repair_ids(vid: str, attempt: int) -> tuple[str, str]:
    """The task ids of attempt `attempt`'s replacement and retry."""
    return f"{vid}.repair{attempt}", f"{vid}.retry{attempt}"


def needs_repair(result: TaskResult, floor: float) -> bool:
    """A source that stopped without its threshold (on a plateau or at its budget) with a final success below
    `floor` (`failed_source_floor`): the one the floor rule would drop."""
    return not result.is_target and not result.reached_threshold and result.final_success < floor


def reason(result: TaskResult, threshold: PlanThreshold) -> str:
    """How the source stopped, in words: 'stopped on a plateau at 20,496 interactions, success 0.07 over 40
    episodes (threshold 0.5 over 40)'."""
    how = {"plateau": "on a plateau", "budget": "at its budget"}.get(result.stop_reason, result.stop_reason)
    value = result.final_success if threshold.metric == "success" else result.final_return
    episodes = min(result.episodes, threshold.window)
    return (
        f"stopped {how} at {result.interactions:,} interactions, {threshold.metric} {value:.2f} over "
        f"{episodes} episode{'s' * (episodes != 1)} (threshold {threshold.value:g} over {threshold.window})"
    )


def replacement_spec(spec: TaskSpec, repair: PlanRepair, task_id: str) -> TaskSpec:
    """The source's task with the replacement's initial state (the same DFA node, accepting set, env)."""
    return dataclasses.replace(spec, vertex_id=task_id, initial=repair.initial)


def retry_spec(spec: TaskSpec, task_id: str) -> TaskSpec:
    return dataclasses.replace(spec, vertex_id=task_id)
