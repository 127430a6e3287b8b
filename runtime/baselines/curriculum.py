"""AGCL's own methods as benchmark methods: the compiled curriculum (graph, sequence or `jump = paper`) run by
the executor, reported as a `MethodResult`.

Which curriculum runs is the plan's: the benchmark compiles one plan per variant from the same `.agcl` file
(`curriculum graph`, `curriculum sequence`, `jump = paper`, `curriculum auto`), and `run` / `run_auto` run
whichever it is given.
`scratch.py` is the same run on a one-stage curriculum holding only the target. The result's details give
every task's interactions, whether it reached its threshold, its final success and what its network
started from (`start`: "scratch" where every source it transfers from was dropped), and, for a plan with
sources, the target's (`target_start`): a target that starts from scratch after its sources shows the
curriculum paid for sources it did not use.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path

from agcl_dsl.plan import Plan
from runtime.baselines import MethodResult, Progress
from runtime.dqn import DQNConfig
from runtime.executor import RunOutcome, RunSettings, execute
from runtime.train import SourceUse


def start_of(sources: Sequence[SourceUse]) -> str:
    """What a task's network started from: "transferred" (Σβ·Q of the sources it kept) or "scratch" (it has
    no source, or every one was dropped: `runtime.transfer_policy`)."""
    return "transferred" if any(not use.dropped for use in sources) else "scratch"


def result_of(name: str, outcome: RunOutcome, settings: RunSettings) -> MethodResult:
    """The executor's outcome in the benchmark's terms (sources laid end to end before the target)."""
    target_id = outcome.order[-1][0]
    sources = sum(o.result.interactions for vid, o in outcome.outcomes.items() if vid != target_id)
    target = outcome.outcomes[target_id].result
    held = target.threshold_interactions
    reached_at = None if held is None else sources + int(held)
    details = {
        "tasks": {
            vid: {
                "interactions": o.result.interactions,
                "reached": o.result.reached_threshold,
                "final_success": o.result.final_success,
                "start": start_of(o.result.sources),
                "relabelled_episodes": o.result.relabelled_episodes,
            }
            for vid, o in sorted(outcome.outcomes.items())
        }
    }
    if len(outcome.outcomes) > 1:  # a plan with sources: did the target use any of them?
        details["target_start"] = start_of(target.sources)
    return MethodResult.of(
        name,
        settings,
        reached_at,
        sources + int(target.interactions),
        sources,
        target.interactions,
        target.final_success,
        ((sources + p.interactions, p.success) for p in target.curve),
        details,
    )


def run(
    plan: Plan, out_dir: Path, settings: RunSettings, config: DQNConfig, progress: Progress | None = None
) -> MethodResult:
    outcome = execute(plan, out_dir, dataclasses.replace(settings, scratch=False), config, progress)
    return result_of(f"agcl-{plan.curriculum.kind}", outcome, settings)


def run_auto(
    plan: Plan, out_dir: Path, settings: RunSettings, config: DQNConfig, progress: Progress | None = None
) -> MethodResult:
    """`agcl-auto`: the plan `curriculum auto` compiled (its `auto` record says which strategy, with its
    `training.shaping`), run as any other; the record's choice is kept in the result's details."""
    result = dataclasses.replace(run(plan, out_dir, settings, config, progress), method="agcl-auto")
    if plan.auto is not None:
        chosen = {"strategy": plan.auto.strategy, "shaping": plan.auto.shaping}
        result = dataclasses.replace(result, details={**result.details, "auto": chosen})
    return result
