"""AGCL's own methods as benchmark methods: the compiled curriculum (graph, sequence or `jump = paper`) run by
the executor, reported as a `MethodResult`.

Which curriculum runs is the plan's: the benchmark compiles one plan per variant from the same `.agcl` file
(`curriculum graph`, `curriculum sequence`, `jump = paper`, `curriculum auto`), and `run` / `run_auto` run
whichever it is given.
`scratch.py` is the same run on a one-stage curriculum holding only the target.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from agcl_dsl.plan import Plan
from runtime.baselines import MethodResult, Progress
from runtime.dqn import DQNConfig
from runtime.executor import RunOutcome, RunSettings, execute


def result_of(name: str, outcome: RunOutcome, settings: RunSettings) -> MethodResult:
    """The executor's outcome in the benchmark's terms (sources laid end to end before the target)."""
    target_id = outcome.order[-1][0]
    sources = sum(o.result.interactions for vid, o in outcome.outcomes.items() if vid != target_id)
    target = outcome.outcomes[target_id].result
    reached = target.threshold_interactions is not None
    spent = target.threshold_interactions if reached else target.interactions
    curve = tuple((sources + p.interactions, p.success) for p in target.curve)
    details = {
        "tasks": {
            vid: {"interactions": o.result.interactions, "reached": o.result.reached_threshold}
            for vid, o in sorted(outcome.outcomes.items())
        }
    }
    return MethodResult(
        method=name,
        seed=settings.seed,
        budget=settings.budget,
        reached=reached,
        time_to_threshold=sources + int(spent),
        source_interactions=sources,
        target_interactions=target.interactions,
        final_success=target.final_success,
        curve=curve,
        details=details,
    )


def run(
    plan: Plan,
    out_dir: Path,
    settings: RunSettings,
    config: DQNConfig,
    progress: Progress | None = None,
) -> MethodResult:
    outcome = execute(plan, out_dir, dataclasses.replace(settings, scratch=False), config, progress)
    return result_of(f"agcl-{plan.curriculum.kind}", outcome, settings)


def run_auto(
    plan: Plan,
    out_dir: Path,
    settings: RunSettings,
    config: DQNConfig,
    progress: Progress | None = None,
) -> MethodResult:
    """`agcl-auto`: the plan `curriculum auto` compiled (its `auto` record says which strategy, with its
    `training.shaping`), run as any other; the record's choice is kept in the result's details."""
    outcome = execute(plan, out_dir, dataclasses.replace(settings, scratch=False), config, progress)
    result = result_of("agcl-auto", outcome, settings)
    if plan.auto is not None:
        chosen = {"strategy": plan.auto.strategy, "shaping": plan.auto.shaping}
        result = dataclasses.replace(result, details={**result.details, "auto": chosen})
    return result
