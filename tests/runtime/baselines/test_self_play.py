"""Asymmetric self-play: Alice's reward on scripted games, what is counted, the 10% share, determinism."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from runtime.baselines import METHODS, MethodResult, run_method
from runtime.baselines import self_play as sp
from runtime.dqn import DQNConfig
from runtime.envs import PANDA_ID, SURROGATE_ID, TURTLEBOT_ID
from runtime.envs.snapshot import InventoryGoal
from runtime.envs.world import LEFT
from runtime.executor import RunSettings
from runtime.product import ProductVecEnv
from tests.runtime.compiled import compiled_plan

CONFIG = DQNConfig(hidden=(16,), num_envs=4, batch_size=32, interactions_per_update=8, learning_starts=200)


def short_plan(max_steps: int = 40):
    """tree_and_rock with short target episodes, so a short run holds many episodes and several rounds."""
    plan = compiled_plan("tree_and_rock")
    settings = dict(plan.environment.settings) | {"max_steps": max_steps}
    env = dataclasses.replace(plan.environment, settings=tuple(sorted(settings.items())))
    return dataclasses.replace(plan, environment=env)


def new_run(seed: int = 0, budget: int = 10_000) -> sp.SelfPlayRun:
    plan = short_plan()
    return sp.SelfPlayRun(sp.target_spec(plan), plan.training.threshold, RunSettings(budget, seed), CONFIG)


def script(run: sp.SelfPlayRun, stop_turn: np.ndarray) -> dict[str, list[np.ndarray]]:
    """Alice turns left until her turn stop_turn[i], then STOPs; Bob turns left. Records what each saw."""
    seen: dict[str, list[np.ndarray]] = {"alice": [], "bob": []}

    def alice(obs, eps, rng):
        seen["alice"].append(obs.copy())
        turn = len(seen["alice"])
        return np.where(turn == stop_turn, run.stop, LEFT)

    def bob(obs, eps, rng):
        seen["bob"].append(obs.copy())
        return np.full(len(obs), LEFT)

    run.alice.act, run.bob.act = alice, bob
    return seen


def test_alice_reward_is_bob_steps_beyond_hers_on_scripted_games(monkeypatch):
    run = new_run()
    stop_turn = np.array([1, 10, 50, 100])
    script(run, stop_turn)
    monkeypatch.setattr(sp, "_matches", lambda state, nodes, *goal: np.zeros(len(nodes), bool))
    run.self_play_round()  # Bob never matches: each game ends when the turns reach t_max = 150
    t_bob = sp.SELF_PLAY_STEPS - stop_turn
    expected = sp.SELF_PLAY_REWARD_SCALE * np.maximum(0, t_bob - stop_turn)
    alice = run.alice.buffer
    rows = alice.rows[: alice.size].numpy()
    o = alice.obs_size
    last = rows[rows[:, 2 * o + 2] == 1.0]  # her terminal transitions: the STOPs
    assert sorted(last[:, 2 * o + 1].tolist()) == pytest.approx(sorted(expected.tolist()))
    assert (last[:, 2 * o] == run.stop).all() and len(last) == 4
    assert alice.size == (stop_turn - 1).sum() + 4  # one transition per env step, one per STOP
    assert run.alice_interactions == (stop_turn - 1).sum()
    assert run.bob_interactions == t_bob.sum() == run.bob.buffer.size
    assert run.interactions == run.alice_interactions + run.bob_interactions
    bob_rows = run.bob.buffer.rows[: run.bob.buffer.size].numpy()
    b = run.bob.buffer.obs_size
    assert (
        np.allclose(bob_rows[:, 2 * b + 1], -sp.SELF_PLAY_REWARD_SCALE) and not bob_rows[:, 2 * b + 2].any()
    )
    assert run.self_play_episodes == 4 and run.bob_reached == 0


def test_bob_starts_where_alice_started_and_matches_an_unchanged_state(monkeypatch):
    run = new_run()
    stop_turn = np.array([1, 2, 3, 6])
    seen = script(run, stop_turn)
    run.self_play_round()
    # Alice only turned: inventory and DFA node are those of s_0, so Bob reaches her state at once (t_B = 0)
    assert run.bob_reached == 4 and run.bob_steps == 0 and run.bob_interactions == 0
    alice = run.alice.buffer
    o = alice.obs_size
    rewards = alice.rows[: alice.size, 2 * o + 1].numpy()
    assert not rewards.any()  # r_A = max(0, 0 - t_A) = 0
    # a game where Bob must act: his first observation is Alice's first (the same layout and pose)
    run = new_run()
    seen = script(run, np.array([3, 3, 3, 3]))
    monkeypatch.setattr(sp, "_matches", lambda state, nodes, *goal: np.zeros(len(nodes), bool))
    run.self_play_round()
    size = run.target.observation_size
    bob_first = seen["bob"][3]  # ticks 1-3 were Alice's turns (the third her STOP); Bob acts from tick 4
    np.testing.assert_array_equal(bob_first[:, :size], seen["alice"][0][:, :size])
    assert not np.array_equal(seen["alice"][2][:, :size], seen["alice"][0][:, :size])  # she had turned
    assert (bob_first[:, -1] == 1).all()  # the self-play flag


def test_the_total_counts_alice_bob_and_the_target_as_the_run_made_them(monkeypatch, tmp_path):
    games: list[tuple[int, int]] = []
    reward = sp.alice_reward
    monkeypatch.setattr(sp, "alice_reward", lambda a, b: games.append((a, b)) or reward(a, b))
    target_steps = []
    step = ProductVecEnv.step
    monkeypatch.setattr(ProductVecEnv, "step", lambda self, a: target_steps.append(len(a)) or step(self, a))
    result = run_method("self-play", short_plan(), tmp_path, RunSettings(8_000, 0), CONFIG)
    alice = sum(a - 1 for a, _ in games)  # t_A counts her STOP turn, which is no env step
    bob = sum(b for _, b in games)
    details = result.details
    assert len(games) == details["self_play_episodes"] > 0 and alice > 0 and bob > 0
    assert details["alice_interactions"] == alice and details["bob_self_play_interactions"] == bob
    assert result.source_interactions == alice + bob
    assert result.target_interactions == sum(target_steps)
    assert details["interactions"] == alice + bob + sum(target_steps)
    spent = result.time_to_threshold
    assert spent == details["interactions"] and spent <= 8_000 + CONFIG.num_envs - 1


def test_self_play_is_a_tenth_of_the_episodes():
    run = new_run(budget=12_000)
    run.train()
    games, targets = run.self_play_episodes, run.target_episodes
    assert run.rounds >= 3 and games == run.rounds * CONFIG.num_envs
    share = games / (games + targets)
    # between rounds the share falls by up to one round; at the end a round may not fit the budget left
    assert 0.1 - 2 * CONFIG.num_envs / (games + targets) <= share <= 0.1
    assert sp.self_play_due(0, 36, 4) and not sp.self_play_due(0, 35, 4) and not sp.self_play_due(4, 36, 4)


def test_a_short_run_is_a_well_formed_result_and_deterministic_in_the_seed(tmp_path):
    plan = short_plan()
    first = run_method("self-play", plan, tmp_path / "a", RunSettings(5_000, 3), CONFIG)
    again = run_method("self-play", plan, tmp_path / "b", RunSettings(5_000, 3), CONFIG)
    other = run_method("self-play", plan, tmp_path / "c", RunSettings(5_000, 4), CONFIG)
    assert isinstance(first, MethodResult) and first.method == "self-play" and METHODS["self-play"]
    assert (first.seed, first.budget) == (3, 5_000)
    assert first.curve and [n for n, _ in first.curve] == sorted(n for n, _ in first.curve)
    assert first.curve[-1][0] == first.details["interactions"]
    assert all(0.0 <= s <= 1.0 for _, s in first.curve) and 0.0 <= first.final_success <= 1.0
    assert first.reached or first.time_to_threshold == first.details["interactions"]
    assert (tmp_path / "a" / sp.NETWORKS_FILE).exists()
    assert again.untimed() == first.untimed()
    assert dataclasses.replace(other.untimed(), seed=3) != first.untimed()


def test_an_env_without_snapshots_is_a_clear_error(tmp_path, monkeypatch):
    plan = compiled_plan("tree_and_rock")  # in the surrogate Turtlebot world, made unable to say its goals
    plan = dataclasses.replace(plan, environment=dataclasses.replace(plan.environment, id=SURROGATE_ID))
    monkeypatch.delattr(InventoryGoal, "goal_reached")
    with pytest.raises(ValueError, match="snapshot / restore_where"):
        sp.run(plan, tmp_path, RunSettings(1_000, 0), CONFIG)


ROBOT_WORLDS = [("tree_and_rock", SURROGATE_ID), ("tree_and_rock", TURTLEBOT_ID), ("panda", PANDA_ID)]


@pytest.mark.parametrize(("example", "env_id"), ROBOT_WORLDS)
def test_on_the_robot_worlds_bob_starts_where_alice_started(example, env_id, monkeypatch):
    plan = compiled_plan(example)
    settings = dict(plan.environment.settings) | {"max_steps": 40}
    env = dataclasses.replace(plan.environment, id=env_id, settings=tuple(sorted(settings.items())))
    plan = dataclasses.replace(plan, environment=env)

    def new(stop_turn):
        run = sp.SelfPlayRun(sp.target_spec(plan), plan.training.threshold, RunSettings(10_000, 0), CONFIG)
        return run, script(run, np.array(stop_turn))

    run, _ = new([1, 1, 1, 1])  # Alice stops at once: s* = s_0, which the env's own rule matches at t_B = 0
    run.self_play_round()
    assert run.bob_reached == 4 and run.bob_steps == 0 and run.alice_interactions == 0
    run, seen = new([3, 3, 3, 3])
    monkeypatch.setattr(sp, "_matches", lambda state, nodes, *goal: np.zeros(len(nodes), bool))
    run.self_play_round()
    size = run.target.observation_size
    np.testing.assert_array_equal(seen["bob"][3][:, :size], seen["alice"][0][:, :size])  # restored s_0
    assert run.self_play_episodes == 4 and run.bob_interactions == 4 * (sp.SELF_PLAY_STEPS - 3)
    assert run.result().details["match"] == f"{run.play.env.goal_rule} and DFA node"


@pytest.mark.parametrize("option", ["hindsight", "eps_by_node"])
@pytest.mark.parametrize("method", ["self-play", "teacher-student"])
def test_options_by_dfa_path_are_refused_by_the_loops_without_one(tmp_path, method, option):
    config = dataclasses.replace(DQNConfig(), **{option: True})
    with pytest.raises(ValueError, match=f"training option {option}; leave it false"):
        run_method(method, compiled_plan("panda"), tmp_path, RunSettings(budget=1_000, seed=0), config)
