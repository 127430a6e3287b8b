"""The first baseline: learning the target task alone, from scratch, with the same DQN and the same budget.

It is the executor run on a one-stage curriculum holding only the target (no sources, no transfer): same env,
same product, same hyperparameters, same seed derivation, so the comparison with a curriculum differs in one
thing only. `agcl run plan.json --scratch` and bench/curriculum.py use it.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from runtime.dqn import DQNConfig
from runtime.executor import Progress, RunOutcome, RunSettings, execute
from solver.plan import Plan


def run_scratch(
    plan: Plan, out_dir: Path, settings: RunSettings, config: DQNConfig, progress: Progress | None = None
) -> RunOutcome:
    return execute(plan, out_dir, dataclasses.replace(settings, scratch=True), config, progress)
