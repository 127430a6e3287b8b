"""The target task alone, as the executor's scratch run builds it: the baselines that learn only the target.

`target_job` is the `TaskJob` that `execute(..., scratch=True)` trains: the plan's target spec, its
threshold, the whole budget, the seed `task_seed(run seed, target id)` and no initial network. GSRS trains
it with shaping on; QRM reads its env, seed, budget and threshold. `finished` turns one trained target into
the executor's `RunOutcome` (checkpointed under the run's folder as the executor would), so
`curriculum.result_of` reports it (`runtime.baselines.Method.result`).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from agcl_dsl.plan import Plan
from runtime.checkpoints import save_checkpoint
from runtime.dqn import DQNConfig
from runtime.executor import RunOutcome, RunSettings
from runtime.schedule import stages, task_seed, task_specs
from runtime.shaping import DistanceShaping
from runtime.train import TaskJob, TaskOutcome, TaskSpec


def target_spec(plan: Plan) -> TaskSpec:
    """The plan's target task (a CurriculumError unless there is exactly one target)."""
    ((target_id,),) = stages(plan, scratch=True)
    return task_specs(plan)[target_id]


def target_job(
    plan: Plan, settings: RunSettings, config: DQNConfig, shaping: DistanceShaping | None = None
) -> TaskJob:
    spec = dataclasses.replace(target_spec(plan), shaping=shaping)
    return TaskJob(
        spec, config, plan.training.threshold, settings.budget, task_seed(settings.seed, spec.vertex_id), None
    )


def finished(out_dir: Path, outcome: TaskOutcome) -> RunOutcome:
    save_checkpoint(out_dir, outcome)
    vid = outcome.result.vertex_id
    return RunOutcome(((vid,),), {vid: outcome}, ())
