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

`repair_stage` is the executor's step after a stage (the repair tasks trained through its `train`, so they
are checkpointed and resumed like any task); `repair_task_ids` lists every task id a repair could use.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Annotated, Literal

from agcl_dsl.plan import Assignment, Plan, PlanRepair, PlanThreshold
from agcl_dsl.typedjson import Doc
from runtime.checkpoints import CurriculumError
from runtime.dqn import DQNConfig
from runtime.schedule import task_seed
from runtime.train import SourceUse, TaskJob, TaskOutcome, TaskResult, TaskSpec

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


def repair_task_ids(plan: Plan, sources: Sequence[str], config: DQNConfig) -> list[str]:
    """Every task id a repair could use, checked against the plan's own ids (CurriculumError on a clash)."""
    if not config.repair_failed_sources:
        return []
    ids = [
        rid
        for vid in sources
        for attempt in range(1, config.repairs_per_source + 1)
        for rid in repair_ids(vid, attempt)
    ]
    clash = sorted(set(ids) & {v.id for v in plan.curriculum.vertices})
    if clash:
        raise CurriculumError(
            f"vertex {clash[0]!r} has the id of a repair task; rename it or set repair_failed_sources = false"
        )
    return ids


def repair_stage(
    plan: Plan,
    failed: list[TaskJob],
    config: DQNConfig,
    seed: int,
    room: Callable[[], int],
    finished: dict[str, TaskOutcome],
    handed: dict[str, TaskOutcome],
    records: list[RepairRecord],
    train: Callable[[list[TaskJob]], None],
) -> list[str]:
    """Repairs the stage's failed sources (`runtime.repair`), attempt by attempt, the replacements of one
    attempt trained together and then their retries; updates `handed` and `records`; returns the task ids
    trained (or loaded), in order. Each repair task gets its source's budget, at most what `room()` leaves
    of the sources' half of the run's budget (handed out in vertex order); one left without any is not
    trained, and its record says so."""
    ran: list[str] = []
    threshold = plan.training.source_threshold
    why = {job.spec.vertex_id: reason(finished[job.spec.vertex_id].result, threshold) for job in failed}

    def budgeted(jobs: list[TaskJob]) -> list[TaskJob]:
        # the room before any of these ran (a resumed run loads some of them): the same budgets either way
        free = room() + sum(
            finished[j.spec.vertex_id].result.interactions for j in jobs if j.spec.vertex_id in finished
        )
        out = []
        for job in jobs:
            budget = min(job.budget, free)
            if job.spec.vertex_id in finished or budget >= job.config.num_envs:
                out.append(dataclasses.replace(job, budget=budget))
                free -= budget
        return out

    for job in failed:
        if not plan.curriculum.vertex(job.spec.vertex_id).repairs:
            vid = job.spec.vertex_id
            records.append(RepairRecord(vid, 1, why[vid], None, None, (), False, None, False, vid))
    pending = [job for job in failed if plan.curriculum.vertex(job.spec.vertex_id).repairs]
    for attempt in range(1, config.repairs_per_source + 1):
        pending = [j for j in pending if len(plan.curriculum.vertex(j.spec.vertex_id).repairs) >= attempt]
        if not pending:
            break
        tried = []
        for job in pending:
            vid = job.spec.vertex_id
            proposal = plan.curriculum.vertex(vid).repairs[attempt - 1]
            rep_id, _ = repair_ids(vid, attempt)
            spec = replacement_spec(job.spec, proposal, rep_id)
            tried.append((job, proposal, dataclasses.replace(job, spec=spec, seed=task_seed(seed, rep_id))))
        reps = budgeted([rep for _, _, rep in tried])
        train(reps)
        ran += [rep.spec.vertex_id for rep in reps]
        retries = []
        for job, _, rep in tried:
            rep_id = rep.spec.vertex_id
            if rep_id in finished and finished[rep_id].result.reached_threshold:
                _, retry_id = repair_ids(job.spec.vertex_id, attempt)
                retries.append(
                    dataclasses.replace(
                        job,
                        spec=retry_spec(job.spec, retry_id),
                        seed=task_seed(seed, retry_id),
                        init=finished[rep_id].network,
                        init_states=None,
                        sources=(SourceUse(rep_id, 1.0, 1.0, False),),
                    )
                )
        retries = budgeted(retries)
        train(retries)
        ran += [r.spec.vertex_id for r in retries]
        still = []
        for job, proposal, rep in tried:
            vid, rep_id = job.spec.vertex_id, rep.spec.vertex_id
            _, retry_id = repair_ids(vid, attempt)
            trained = rep_id in finished
            learned = trained and finished[rep_id].result.reached_threshold
            retried = learned and retry_id in finished
            retry_ok = retried and finished[retry_id].result.reached_threshold
            handed_on = retry_id if retry_ok else rep_id if learned else vid
            records.append(
                RepairRecord(
                    vid,
                    attempt,
                    why[vid] + ("" if trained else "; no budget left for the replacement"),
                    proposal.kind,
                    rep_id if trained else None,
                    proposal.initial,
                    learned,
                    retry_id if retried else None,
                    retry_ok,
                    handed_on,
                )
            )
            handed[vid] = finished[handed_on]
            if trained and not learned:
                still.append(job)
        pending = still
    return ran
