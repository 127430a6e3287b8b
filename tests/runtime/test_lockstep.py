"""runtime.lockstep: jobs trained side by side with batched updates give train_task's outcome, to the bit."""

from __future__ import annotations

import dataclasses

import numpy as np
import torch

from agcl_dsl.plan import PlanThreshold
from runtime.batched import StackedLearners
from runtime.dqn import DQNConfig, TDLearner, mlp
from runtime.lockstep import batchable, train_in_lockstep
from runtime.train import TaskOutcome, train_task
from tests.runtime.test_train import TINY, _job

SOON = PlanThreshold("success", 0.0, 10)  # holds once 10 episodes have ended: this job stops early


def _same(a: TaskOutcome, b: TaskOutcome) -> None:
    assert a.result.numbers() == b.result.numbers()
    assert a.network["hidden"] == b.network["hidden"]
    for key, value in a.network["weights"].items():
        assert torch.equal(value, b.network["weights"][key]), key
    assert (a.states is None) == (b.states is None)
    if a.states is not None:
        assert np.array_equal(a.states, b.states)


def test_lockstep_outcomes_are_those_of_train_task_alone():
    jobs = [
        _job(seed=0, budget=3_000),
        dataclasses.replace(_job(seed=1, budget=1_600), keep_states=50),  # drops out at its budget
        dataclasses.replace(_job(seed=2, budget=3_000), threshold=SOON),  # drops out at its threshold
    ]
    seen: list[tuple[str, int]] = []
    progress = [None, None, lambda task, interactions, success: seen.append((task, interactions))]
    together = train_in_lockstep(jobs, progress)
    alone = [train_task(job) for job in jobs]
    for mine, single in zip(together, alone, strict=True):
        _same(mine.outcome, single)
    results = [t.outcome.result for t in together]
    assert [r.stop_reason for r in results] == ["budget", "budget", "threshold"]
    assert results[1].interactions == 1_600 and results[2].interactions < 3_000
    assert results[0].updates > results[2].updates > results[1].updates > 0
    # the first job's updates after both others dropped out ran alone, every other one batched
    assert together[1].batched_updates == results[1].updates
    assert together[2].batched_updates == results[2].updates
    assert together[0].batched_updates == results[2].updates
    assert seen and seen[-1] == (jobs[2].spec.vertex_id, results[2].interactions)
    assert all(t.cpu_time_s > 0 and t.wall_time_s > 0 for t in together)


def test_lockstep_n_step_outcomes_are_those_of_train_task_alone():
    config = dataclasses.replace(TINY, n_step=3)
    jobs = [_job(seed=seed, budget=2_000, config=config) for seed in (0, 1)]
    together = train_in_lockstep(jobs)
    for mine, job in zip(together, jobs, strict=True):
        _same(mine.outcome, train_task(job))
        assert mine.batched_updates == mine.outcome.result.updates > 0


def test_a_shape_whose_batched_matmuls_round_otherwise_is_updated_one_learner_at_a_time():
    small = dataclasses.replace(TINY, batch_size=4, hidden=(4,))  # 4 · 4 · actions < 400 multiply-adds
    learners = [TDLearner(mlp(10, small.hidden, 5), mlp(10, small.hidden, 5), small) for _ in range(2)]
    assert not batchable(learners)
    assert batchable([TDLearner(mlp(10, (16,), 5), mlp(10, (16,), 5), TINY) for _ in range(2)])
    jobs = [_job(seed=s, budget=600, config=small) for s in (0, 1)]
    together = train_in_lockstep(jobs)
    for mine, job in zip(together, jobs, strict=True):
        _same(mine.outcome, train_task(job))
        assert mine.batched_updates == 0 < mine.outcome.result.updates


def test_stacking_moves_the_learners_state_into_its_rows():
    learners = [TDLearner(mlp(6, (8,), 3), mlp(6, (8,), 3), DQNConfig()) for _ in range(2)]
    before = [lr.online(torch.ones(1, 6)) for lr in learners]
    stack = StackedLearners(learners)
    stack.online[1].mul_(0.0)  # learner 1's parameters are its row: its module sees the change
    assert torch.equal(learners[0].online(torch.ones(1, 6)), before[0])
    assert not torch.equal(learners[1].online(torch.ones(1, 6)), before[1])
    assert all(p.abs().sum() == 0 for p in learners[1].online.layers[0].parameters())
    learners[0].sync_target()
    assert torch.equal(stack.target[0], stack.online[0])
