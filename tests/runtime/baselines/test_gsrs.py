"""GSRS: the DFA potential, the shaping terms telescope along a trace, the wrapper shapes the reward only, and
the run is scratch's run with the shaped target."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from runtime.baselines import run_method
from runtime.baselines.scratch import run_scratch
from runtime.baselines.target import target_job
from runtime.dqn import DQNConfig
from runtime.executor import RunSettings
from runtime.schedule import task_specs
from runtime.shaping import DistanceShaping, ShapedProductVecEnv, distance_potential, shaping_terms
from runtime.train import make_product_env, train_task
from tests.runtime.compiled import compiled_plan

GAMMA = 0.9
TINY = DQNConfig(learning_starts=200, batch_size=32, hidden=(16, 16), num_envs=8, target_update=50)


def _target(name: str = "pogo_stick"):
    return task_specs(compiled_plan(name))["target"]


def _product(
    shaping: DistanceShaping | None = None, name: str = "pogo_stick", num_envs: int = 8, seed: int = 3
):
    return make_product_env(dataclasses.replace(_target(name), shaping=shaping), num_envs, seed)


def _letter(env, event: str | None) -> int:
    return 0 if event is None else 1 + env.env.event_names.index(event)


def test_potential_is_zero_at_the_goal_minus_scale_farthest_and_lowest_at_dead_ends():
    env = _product()
    phi = distance_potential(env.goal_distance, 1000.0)
    live = env.goal_distance >= 0
    assert np.all(phi[sorted(env.accepting)] == 0.0)
    assert phi[live].min() == -1000.0
    assert np.all(phi[~live] < phi[live].min())
    order = np.argsort(env.goal_distance[live])  # farther from the goal: lower potential
    assert np.all(np.diff(phi[live][order]) <= 0)


@pytest.mark.parametrize(
    ("events", "terminal"),
    [
        (["collect trees", None, "collect trees", None, None, "collect rocks", "craft"], True),  # the goal
        (["collect rocks", None, "collect trees"], False),  # cut by the time limit
        (["collect trees", "craft"], True),  # a craft too early: dead end
    ],
)
def test_discounted_shaping_telescopes_along_a_trace(events, terminal):
    env = _product()
    phi = distance_potential(env.goal_distance, 1000.0)
    nodes = [env.dfa.initial]
    for e in events:
        nodes.append(int(env.table[nodes[-1], _letter(env, e)]))
    last_live_non_goal = env.goal_distance[nodes[-1]] >= 1
    assert last_live_non_goal != terminal  # the trace ends where the test says it does
    done = np.zeros(len(events), dtype=bool)
    done[-1] = terminal
    f = shaping_terms(phi, GAMMA, np.array(nodes[:-1]), np.array(nodes[1:]), done)
    t = len(events)
    end = 0.0 if terminal else phi[nodes[-1]]
    discounted = sum(GAMMA**i * f[i] for i in range(t))
    assert discounted == pytest.approx(GAMMA**t * end - phi[nodes[0]])
    assert len(set(nodes)) > 2  # the trace moves through the DFA


def test_shaping_where_the_node_does_not_change():
    env = _product()
    phi = distance_potential(env.goal_distance, 1000.0)
    nodes = np.flatnonzero(env.table[:, 0] == np.arange(len(env.table)))  # ∅ keeps every node here
    stay = np.zeros(len(nodes), dtype=bool)
    np.testing.assert_allclose(shaping_terms(phi, GAMMA, nodes, nodes, stay), (GAMMA - 1) * phi[nodes])
    assert np.all(shaping_terms(phi, 1.0, nodes, nodes, stay) == 0.0)  # F = 0 for a constant φ and γ = 1
    goal = np.array(sorted(env.accepting))
    assert np.all(shaping_terms(phi, GAMMA, goal, goal, np.zeros(len(goal), bool)) == 0.0)


def test_wrapper_adds_the_shaping_to_the_reward_only():
    plain, shaped = _product(name="tree_and_rock"), _product(DistanceShaping(GAMMA), name="tree_and_rock")
    assert isinstance(shaped, ShapedProductVecEnv)
    phi = distance_potential(plain.goal_distance, plain.goal_reward)
    rng = np.random.default_rng(0)
    np.testing.assert_array_equal(plain.reset(), shaped.reset())
    successes = changes = 0
    for _ in range(600):
        actions = rng.integers(0, plain.num_actions, size=plain.num_envs)
        node = plain.dfa_nodes
        a, b = plain.step(actions), shaped.step(actions)
        for name in ("obs", "next_obs", "terminated", "truncated", "done", "success", "event"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
        np.testing.assert_array_equal(a.episode_return[a.done], b.episode_return[b.done])  # unshaped
        next_node = plain.table[node, a.event.astype(np.int64) + 1]
        expected = shaping_terms(phi, GAMMA, node, next_node, a.terminated)
        np.testing.assert_allclose(b.reward - a.reward, expected, rtol=1e-5, atol=1e-3)
        successes += int(a.success.sum())
        changes += int((next_node != node).sum())
    assert successes > 0 and changes > successes  # goal rewards and sub-goal steps were both seen


def test_gsrs_is_scratchs_run_with_the_shaped_target(tmp_path):
    plan, settings = compiled_plan("tree_and_rock"), RunSettings(budget=1_600, seed=4, workers=1)
    scratch = run_scratch(plan, tmp_path / "scratch", settings, TINY).outcomes["target"].result
    unshaped = train_task(target_job(plan, settings, TINY))
    assert unshaped.result.numbers() == scratch.numbers()  # the same job as the executor's scratch run
    shaped = run_method("gsrs", plan, tmp_path / "gsrs", settings, TINY)
    again = run_method("gsrs", plan, tmp_path / "gsrs2", settings, TINY)
    assert shaped.method == "gsrs" and shaped.source_interactions == 0
    assert shaped.target_interactions == scratch.interactions == 1_600
    assert shaped.untimed() == again.untimed()
    shaped_job = target_job(plan, settings, TINY, DistanceShaping(TINY.gamma))
    assert (shaped_job.seed, shaped_job.budget) == (scratch.seed, scratch.budget)
    trained = train_task(shaped_job)  # it learned from other rewards
    assert not torch.equal(trained.network["weights"]["4.bias"], unshaped.network["weights"]["4.bias"])
