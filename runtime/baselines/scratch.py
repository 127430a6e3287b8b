"""The first baseline: learning the target task alone, from scratch, with the same DQN and the same budget.

It is the executor's run on a one-stage curriculum holding only the target (no sources, no transfer): same
env, same product, same hyperparameters, same seed derivation, so the comparison with a curriculum differs
in one thing only. `agcl run plan.json --scratch` runs it through the executor (`run_scratch`); `agcl bench`
runs its one job (`job`: the `TaskJob` that run trains, `runtime.baselines.target`) and reports it
(`result`), alone (`run`) or beside other seeds' (`runtime.lockstep`, `agcl bench --batch-seeds`).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from agcl_dsl.plan import Plan
from runtime.baselines import MethodResult, Progress
from runtime.baselines.curriculum import result_of
from runtime.baselines.target import finished, target_job
from runtime.dqn import DQNConfig
from runtime.executor import RunOutcome, RunSettings, execute
from runtime.train import TaskJob, TaskOutcome, train_task


def run_scratch(
    plan: Plan, out_dir: Path, settings: RunSettings, config: DQNConfig, progress: Progress | None = None
) -> RunOutcome:
    return execute(plan, out_dir, dataclasses.replace(settings, scratch=True), config, progress)


def job(plan: Plan, settings: RunSettings, config: DQNConfig) -> TaskJob:
    """The one task the method trains: the target, as `run_scratch` trains it."""
    return target_job(plan, settings, config)


def result(out_dir: Path, outcome: TaskOutcome, settings: RunSettings) -> MethodResult:
    """The trained target, checkpointed under out_dir as the executor would, in the benchmark's terms."""
    return result_of("scratch", finished(out_dir, outcome), settings)


def run(
    plan: Plan,
    out_dir: Path,
    settings: RunSettings,
    config: DQNConfig,
    progress: Progress | None = None,
) -> MethodResult:
    return result(out_dir, train_task(job(plan, settings, config), progress), settings)
