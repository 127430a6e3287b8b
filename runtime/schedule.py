"""What each task of a run is, from the plan alone: its spec, its seed, its stage and its budget.

Stages: the plan's, a topological order of the curriculum's edges ending with the target alone (as
`agcl_dsl.plan.check_integrity` checks on load); the tasks of one stage are independent.

Budgets, with N the run's total budget in interactions (sources included): each source task gets
min(plan.training.source_budget, N / (2·#sources)) — together the sources never take more than half of N —
(with `budget_by_prediction`, the same total split in proportion to plan.json's predicted interactions of
each source) and stops early when plan.training.source_threshold holds or, with a plateau minimum that
`plateau_min_predicted` may raise from the source's prediction, on a plateau; the target gets N minus what
the sources (and repairs) used (`runtime.executor`).

Seeds: each task's seed is derived from (run seed, task id) by SHA-256, never from execution order, so a
stage's tasks may finish in any order and a resumed run gives the same numbers as an uninterrupted one.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from agcl_dsl.plan import Plan
from runtime.dqn import DQNConfig
from runtime.train import TaskSpec

if TYPE_CHECKING:
    from runtime.executor import RunSettings


def task_seed(seed: int, vertex_id: str) -> int:
    digest = hashlib.sha256(f"{seed}:{vertex_id}".encode()).digest()
    return int.from_bytes(digest[:4], "little")


def task_specs(plan: Plan) -> dict[str, TaskSpec]:
    env = plan.environment
    return {
        v.id: TaskSpec(
            vertex_id=v.id,
            env_id=env.id,
            classes=plan.classes,
            initial=v.initial,
            settings=env.settings,
            dfa=plan.dfa,
            accepting=v.accepting if v.accepting else (v.dfa_node,),
            propositions=plan.propositions,
            observe_dfa_state=plan.observe_dfa_state,
            is_target=v.is_target,
        )
        for v in plan.curriculum.vertices
    }


def stages(plan: Plan, scratch: bool = False) -> tuple[tuple[str, ...], ...]:
    """The plan's stages, as `agclc compile` wrote them (vertex ids sorted within a stage; the last stage is
    the target alone: `agcl_dsl.plan.check_integrity` guarantees a topological order); scratch: the target."""
    return (plan.curriculum.stages[-1],) if scratch else plan.curriculum.stages


def task_budgets(plan: Plan, settings: RunSettings, sources: Sequence[str]) -> int:
    """The per-source budget (the module docstring)."""
    if not sources:
        return 0
    share = settings.budget // (2 * len(sources))
    given = plan.training.source_budget
    return min(share, given) if given is not None else share


def predictions(plan: Plan, sources: Sequence[str]) -> dict[str, int] | None:
    """Each source's predicted interactions (plan.json's `predicted_interactions`); None unless all have
    one."""
    found = {vid: plan.curriculum.vertex(vid).predicted_interactions for vid in sources}
    if not sources or any(p is None for p in found.values()):
        return None
    return {vid: int(p) for vid, p in found.items() if p is not None}


def source_budgets(
    plan: Plan, settings: RunSettings, sources: Sequence[str], config: DQNConfig
) -> dict[str, int]:
    """Each source's budget: the equal share of `task_budgets`, or with `config.budget_by_prediction` and a
    prediction for every source, the same total (#sources × the share) split in proportion to the
    predictions (rounded down, at least 1, at most plan.training.source_budget)."""
    share = task_budgets(plan, settings, sources)
    predicted = predictions(plan, sources) if config.budget_by_prediction else None
    if predicted is None:
        return {vid: share for vid in sources}
    pool, total, given = share * len(sources), sum(predicted.values()), plan.training.source_budget
    out = {vid: max(1, pool * p // total) for vid, p in predicted.items()}
    return {vid: min(b, given) if given is not None else b for vid, b in out.items()}


def plateau_minimum(plan: Plan, vid: str, config: DQNConfig) -> int:
    """The source's plateau minimum: `plateau_min_interactions`, or with `plateau_min_predicted` = f > 0 and a
    prediction P for it, max(plateau_min_interactions, ⌈f·P⌉)."""
    predicted = plan.curriculum.vertex(vid).predicted_interactions
    if config.plateau_min_predicted <= 0 or predicted is None:
        return config.plateau_min_interactions
    return max(config.plateau_min_interactions, math.ceil(config.plateau_min_predicted * predicted))
