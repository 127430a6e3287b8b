"""The first baseline: learning the target task alone, from scratch, with the same DQN and the same budget.

It is the executor run on a one-stage curriculum holding only the target (no sources, no transfer): same env,
same product, same hyperparameters, same seed derivation, so the comparison with a curriculum differs in one
thing only. `agcl run plan.json --scratch` and `agcl bench` use it.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from agcl_dsl.plan import Plan
from runtime.baselines import MethodResult, Progress
from runtime.baselines.curriculum import result_of
from runtime.dqn import DQNConfig
from runtime.executor import RunOutcome, RunSettings, execute


def run_scratch(
    plan: Plan, out_dir: Path, settings: RunSettings, config: DQNConfig, progress: Progress | None = None
) -> RunOutcome:
    return execute(plan, out_dir, dataclasses.replace(settings, scratch=True), config, progress)


def run(
    plan: Plan,
    out_dir: Path,
    settings: RunSettings,
    config: DQNConfig,
    progress: Progress | None = None,
) -> MethodResult:
    outcome = run_scratch(plan, out_dir, settings, config, progress)
    return result_of("scratch", outcome, settings)
