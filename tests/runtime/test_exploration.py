"""The exploration levers, each off by default: ε's decay sized to the task's horizon (`eps_decay_horizons`,
`runtime.dqn.sized_to_task`) and action repeat (the env setting `action_repeat`, `runtime.envs.repeat`).
Each is deterministic per seed and leaves every default run as it was."""

from __future__ import annotations

import dataclasses

import pytest

from agcl_dsl.frontend import check_source
from agcl_dsl.learners import LEARNERS
from agcl_dsl.plan import PlanThreshold
from runtime.dqn import DQNConfig, TrainingOptionError, epsilon, sized_to_task
from runtime.executor import task_specs
from runtime.train import TaskJob, train_task
from tests.agcl_dsl.test_golden_diagnostics import BASE
from tests.runtime.compiled import compiled_plan

TINY = DQNConfig(
    learning_starts=200, batch_size=32, hidden=(16, 16), num_envs=8, target_update=50, log_every=256
)
NEVER = PlanThreshold("success", 2.0, 40)  # unreachable: every job runs its whole budget


def _job(config: DQNConfig, budget: int = 2_400, seed: int = 0, task: str = "target") -> TaskJob:
    return TaskJob(task_specs(compiled_plan("tree_and_rock"))[task], config, NEVER, budget, seed, None)


# --- ε sized to the task ----------------------------------------------------------------------------------


def test_the_default_schedule_is_untouched():
    assert DQNConfig().eps_decay_horizons == 0.0
    config = DQNConfig()
    assert sized_to_task(config, 300) is config


def test_eps_decays_over_the_given_horizons_in_every_sub_env():
    config = sized_to_task(DQNConfig(eps_decay_horizons=2.5, num_envs=16), 300)
    assert config.eps_decay == 2.5 * 300 * 16 == 12_000
    assert epsilon(config, 6_000, False) == pytest.approx((1.0 + 0.05) / 2)
    assert epsilon(config, 12_000, False) == pytest.approx(0.05)
    assert epsilon(config, 3_000, True) == pytest.approx(0.5 + 0.25 * (0.05 - 0.5))
    capped = sized_to_task(DQNConfig(eps_decay_horizons=1e6, num_envs=1024), 10**9)
    assert capped.eps_decay == LEARNERS["dqn"].option("eps_decay").hi


def test_training_follows_the_sized_schedule_deterministically():
    """The learning curve records ε: with eps_decay_horizons = h it decays over h · max_steps · num_envs
    interactions (the grid's horizon is 150), and the same job gives the same numbers."""
    sized = dataclasses.replace(TINY, eps_decay_horizons=1.5)
    a, b = train_task(_job(sized)), train_task(_job(sized))
    assert a.result.numbers() == b.result.numbers()
    decay = 1.5 * 150 * 8
    for point in a.result.curve:  # a point's ε is the one its last step acted with, 8 interactions before
        before = point.interactions - 8
        assert point.epsilon == pytest.approx(1.0 + min(1.0, before / decay) * (0.05 - 1.0))
    default = train_task(_job(TINY))
    assert [p.epsilon for p in default.result.curve] != [p.epsilon for p in a.result.curve]
    for point in default.result.curve:
        before = point.interactions - 8
        assert point.epsilon == pytest.approx(1.0 + min(1.0, before / 20_000) * (0.05 - 1.0))


def test_a_bad_value_is_refused_by_the_runtime_and_by_agclc_check():
    with pytest.raises(TrainingOptionError, match="eps_decay_horizons"):
        DQNConfig.from_options({"eps_decay_horizons": -1})
    with pytest.raises(TrainingOptionError, match="eps_decay_horizons"):
        DQNConfig.from_options({"eps_decay_horizons": True})
    assert DQNConfig.from_options({"eps_decay_horizons": "12.5"}).eps_decay_horizons == 12.5
    source = BASE.replace("training { ", "training { eps_decay_horizons = -2; ", 1)
    codes = [d.code for d in check_source(source, "bad.agcl").diagnostics]
    assert "E027" in codes
    ok = BASE.replace("training { ", "training { eps_decay_horizons = 25; ", 1)
    assert not [d for d in check_source(ok, "ok.agcl").diagnostics if d.severity == "error"]
