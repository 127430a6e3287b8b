"""`training { shaping = dfa_distance; }` (runtime.shaping.plan_shaping): every task of the plan, sources and
target, learns with the potential of its own goal; with Σβ·Q transfer the success counts, the threshold and
the reported returns stay the unshaped task's, and the shaping does reach the learner."""

from __future__ import annotations

import dataclasses

import numpy as np
import torch

from agcl_dsl.frontend import check_source
from runtime.dqn import DQNConfig
from runtime.executor import RunSettings, execute
from runtime.schedule import task_specs
from runtime.shaping import DistanceShaping, ShapedProductVecEnv, distance_potential, plan_shaping
from runtime.train import make_product_env
from solver.compile import compile_model
from tests.runtime.compiled import EXAMPLES, compiled_plan

TINY = DQNConfig(learning_starts=200, batch_size=32, hidden=(16, 16), num_envs=8, target_update=50)


def _shaped_plan(name: str = "tree_and_rock"):
    text = (EXAMPLES / f"{name}.agcl").read_text()
    text = text.replace("training {", "training {\n  shaping = dfa_distance;", 1)
    result = check_source(text, f"{name}.agcl")
    assert result.model is not None, result.errors
    return compile_model(result.model).plan


def _run(plan, tmp_path, config: DQNConfig, budget: int = 2_400):
    jobs = []
    out = execute(plan, tmp_path, RunSettings(budget=budget, seed=2, workers=1), config, on_start=jobs.append)
    return out, jobs


def test_the_setting_reaches_the_plan_and_only_it_shapes():
    plan = _shaped_plan()
    assert plan.training.shaping == "dfa_distance"
    assert plan_shaping(plan, 0.9) == DistanceShaping(0.9)
    assert plan_shaping(compiled_plan("tree_and_rock"), 0.9) is None
    assert compiled_plan("tree_and_rock").training.shaping == "none"


def test_every_task_is_shaped_by_its_own_goal(tmp_path):
    plan = _shaped_plan()
    assert plan.curriculum.edges  # a curriculum with transfer
    _, jobs = _run(plan, tmp_path, dataclasses.replace(TINY, learning_starts=10**6), budget=800)
    assert sorted(j.spec.vertex_id for j in jobs) == sorted(v.id for v in plan.curriculum.vertices)
    own = 0
    for job in jobs:
        assert job.spec.shaping == DistanceShaping(TINY.gamma)
        env = make_product_env(job.spec, 1, 0)
        assert isinstance(env, ShapedProductVecEnv)
        v = plan.curriculum.vertex(job.spec.vertex_id)
        phi = distance_potential(env.goal_distance, env.product.goal_reward)
        goal = set(v.accepting)
        assert all(phi[n] == 0.0 for n in goal)  # zero exactly at the task's own goal
        assert all(phi[n] < 0.0 for n in range(len(phi)) if n not in goal)
        if goal != set(
            plan.curriculum.vertex("target").accepting
        ):  # a source's potential is not the target's
            target = make_product_env(task_specs(plan)["target"], 1, 0)
            assert not np.array_equal(env.goal_distance, target.goal_distance)
            own += 1
    assert own > 0  # some source's goal is not the target's


def test_success_counts_and_the_threshold_stay_unshaped_with_transfer(tmp_path):
    # no learning update before the budget ends: the actions are the (transferred) networks' and the seeds',
    # never the rewards', so a shaped and an unshaped run act alike and every count must be equal
    frozen = dataclasses.replace(TINY, learning_starts=10**6)
    shaped, _ = _run(_shaped_plan(), tmp_path / "shaped", frozen)
    plain, _ = _run(compiled_plan("tree_and_rock"), tmp_path / "plain", frozen)
    assert set(shaped.outcomes) == set(plain.outcomes)
    successes = 0
    for vid, o in shaped.outcomes.items():
        a, b = o.result, plain.outcomes[vid].result
        assert a.numbers() == b.numbers(), vid  # episodes, success, returns, threshold, curve
        successes += sum(p.success > 0 for p in a.curve)
    assert any(o.result.transferred for o in shaped.outcomes.values())
    assert successes > 0  # the counts compared are not all empty


def test_the_shaping_reaches_the_learner(tmp_path):
    shaped, _ = _run(_shaped_plan(), tmp_path / "shaped", TINY)
    plain, _ = _run(compiled_plan("tree_and_rock"), tmp_path / "plain", TINY)
    differs = [
        not torch.equal(
            shaped.outcomes[v].network["weights"]["4.bias"], plain.outcomes[v].network["weights"]["4.bias"]
        )
        for v in shaped.outcomes
    ]
    assert all(differs)
