"""Training one task: deterministic in the job, the update ratio, the trained module is the one returned, the
plateau stop, distillation before training, the kept replay states."""

from __future__ import annotations

import dataclasses

import numpy as np
import torch

from agcl_dsl.plan import PlanThreshold
from runtime.dqn import DQNConfig, mlp, network_from_state, network_state
from runtime.schedule import task_specs
from runtime.stopping import PlateauRule, plateaued
from runtime.train import TaskJob, make_product_env, train_task
from runtime.transfer import combine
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


def test_n_step_jobs_are_deterministic_and_learn_otherwise_than_one_step():
    config = dataclasses.replace(TINY, n_step=3)
    a, b = train_task(_job(config=config)), train_task(_job(config=config))
    assert a.result.numbers() == b.result.numbers()
    for key, value in a.network["weights"].items():
        assert torch.equal(value, b.network["weights"][key]), key
    one_step = train_task(_job())
    assert not torch.equal(a.network["weights"]["0.weight"], one_step.network["weights"]["0.weight"])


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


def test_a_flat_curve_stops_on_a_plateau_only_when_asked():
    config = dataclasses.replace(TINY, plateau_window=3, plateau_min_interactions=1_500, log_every=256)
    job = dataclasses.replace(_job(budget=20_000, config=config), stop_on_plateau=True)
    result = train_task(job).result
    rule = PlateauRule(config.plateau_window, config.plateau_min_delta, config.plateau_min_interactions)
    successes = [p.success for p in result.curve]
    assert result.stop_reason == "plateau" and not result.reached_threshold
    assert 1_500 <= result.interactions < 20_000
    assert plateaued(successes, result.interactions, rule)
    assert not plateaued(successes[:-1], result.curve[-2].interactions, rule)  # it stopped at the first one
    unasked = train_task(dataclasses.replace(job, stop_on_plateau=False, budget=3_000)).result
    assert unasked.stop_reason == "budget" and unasked.interactions == 3_000


def test_a_wide_initial_network_is_distilled_before_training_when_states_are_given():
    spec = _job().spec
    env = make_product_env(spec, 1, 0)
    torch.manual_seed(0)
    wide = combine([mlp(env.observation_size, TINY.hidden, env.num_actions) for _ in range(2)], [0.5, 0.5])
    states = np.random.default_rng(0).random((500, env.observation_size), dtype=np.float32)
    config = dataclasses.replace(TINY, distill_steps=50)
    job = _job(budget=400, init=network_state(wide), config=config)
    distilled = train_task(dataclasses.replace(job, init_states=states))
    assert distilled.result.init == "distilled" and distilled.result.transferred
    assert distilled.network["hidden"] == list(TINY.hidden)
    assert 0 < distilled.result.distill_wall_time_s <= distilled.result.wall_time_s
    assert distilled.result.interactions == 400  # the distillation used no env interaction
    as_is = train_task(job)
    assert as_is.result.init == "transfer" and as_is.network["hidden"] == [32, 32]
    assert as_is.result.distill_wall_time_s == 0.0
    assert train_task(_job(budget=400)).result.init == "scratch"


def test_kept_replay_states_are_a_deterministic_bounded_sample():
    job = dataclasses.replace(_job(budget=1_600), keep_states=1_000)
    a, b = train_task(job), train_task(job)
    assert a.states is not None and a.states.dtype == np.float32
    assert a.states.shape == (1_000, make_product_env(job.spec, 1, 0).observation_size)
    assert np.array_equal(a.states, b.states)
    assert len(np.unique(a.states, axis=0)) > 100  # drawn from the whole buffer, not one state repeated
    assert train_task(dataclasses.replace(job, keep_states=5_000)).states.shape[0] == 1_600  # all it has
    assert train_task(_job(budget=1_600)).states is None
