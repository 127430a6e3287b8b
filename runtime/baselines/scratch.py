"""The first baseline: learning the target task alone, from scratch, with the same DQN and the same budget.

It is the executor's run on a one-stage curriculum holding only the target (no sources, no transfer): same
env, same product, same hyperparameters, same seed derivation, so the comparison with a curriculum differs
in one thing only. `agcl run plan.json --scratch` runs it through the executor (`run_scratch`); `agcl bench`
runs its one job (`job`: the `TaskJob` that run trains, `runtime.baselines.target`) through the method's
registry entry (`runtime.baselines.Method`), alone or beside other seeds' (`runtime.lockstep`,
`agcl bench --batch-seeds`).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from agcl_dsl.plan import Plan
from runtime.baselines import Progress
from runtime.baselines.target import target_job
from runtime.dqn import DQNConfig
from runtime.executor import RunOutcome, RunSettings, execute
from runtime.train import TaskJob


def run_scratch(
    plan: Plan, out_dir: Path, settings: RunSettings, config: DQNConfig, progress: Progress | None = None
) -> RunOutcome:
    return execute(plan, out_dir, dataclasses.replace(settings, scratch=True), config, progress)


def job(plan: Plan, settings: RunSettings, config: DQNConfig) -> TaskJob:
    """The one task the method trains: the target, as `run_scratch` trains it."""
    return target_job(plan, settings, config)
