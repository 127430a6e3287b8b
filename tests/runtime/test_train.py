"""Training one task: deterministic in the job, the update ratio, the trained module is the one returned."""

from __future__ import annotations

import dataclasses

import torch

from runtime.dqn import DQNConfig, network_from_state
from runtime.executor import task_specs
from runtime.train import TaskJob, train_task
from solver.plan import PlanThreshold
from tests.runtime.compiled import compiled_plan

TINY = DQNConfig(learning_starts=200, batch_size=32, hidden=(16, 16), num_envs=8, target_update=50)
NEVER = PlanThreshold("success", 2.0, 40)  # unreachable: every job runs its whole budget


def _job(seed: int = 0, budget: int = 2_000, init: dict | None = None, config: DQNConfig = TINY) -> TaskJob:
    return TaskJob(task_specs(compiled_plan("pogo_stick"))["target"], config, NEVER, budget, seed, init)


def test_same_job_same_numbers_and_weights():
    a, b = train_task(_job()), train_task(_job())
    assert a.result.numbers() == b.result.numbers()
    for key, value in a.network["weights"].items():
        assert torch.equal(value, b.network["weights"][key]), key
    other = train_task(_job(seed=1))
    assert not torch.equal(other.network["weights"]["0.weight"], a.network["weights"]["0.weight"])


def test_update_count_follows_the_ratio():
    for ratio in (1, 2, 4, 16):
        config = dataclasses.replace(TINY, interactions_per_update=ratio)
        result = train_task(_job(config=config)).result
        assert result.interactions == 2_000
        assert result.updates == (result.interactions - config.learning_starts) // ratio


def test_the_returned_network_is_the_trained_one():
    start = train_task(_job(budget=8)).network  # before learning_starts: no update, the initial weights
    trained = train_task(_job(init=start)).network
    assert trained["hidden"] == start["hidden"]
    for key, value in start["weights"].items():
        assert not torch.equal(trained["weights"][key], value), key
    x = torch.randn(4, start["inputs"])
    assert not torch.equal(network_from_state(trained)(x), network_from_state(start)(x))
