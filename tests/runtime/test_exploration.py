"""The exploration levers, each off by default: ε's decay sized to the task's horizon (`eps_decay_horizons`,
`runtime.dqn.sized_to_task`), ε by DFA node (`eps_by_node`, `runtime.dqn.Exploration`) and action repeat (the
env setting `action_repeat`, `runtime.envs.repeat`).
Each is deterministic per seed and leaves every default run as it was."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from agcl_dsl.frontend import check_source
from agcl_dsl.learners import LEARNERS
from agcl_dsl.plan import PlanThreshold
from runtime.dqn import (
    DQNConfig,
    Exploration,
    TrainingOptionError,
    epsilon,
    epsilons,
    sized_to_task,
)
from runtime.schedule import task_specs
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


# --- ε by DFA node ------------------------------------------------------------------------------------------


def test_epsilons_is_epsilon_entry_by_entry():
    config = DQNConfig(eps_decay=1_000)
    counts = [0, 1, 333, 999, 1_000, 10**7]
    for transferred in (False, True):
        got = epsilons(config, np.array(counts, dtype=np.float64), transferred)
        assert got.tolist() == [epsilon(config, c, transferred) for c in counts]
    assert epsilons(config, np.array([999.5]), False)[0] == pytest.approx(1.0 + 0.9995 * (0.05 - 1.0))


def test_a_node_reached_late_starts_exploring_from_the_start_value():
    config = DQNConfig(eps_decay=100, eps_start_transfer=0.6, eps_by_node=True)
    explore, transferred = Exploration(config, 3, False), Exploration(config, 3, True)
    for _ in range(25):  # 4 sub-envs in node 0: 100 interactions there
        explore.count(np.zeros(4, dtype=np.int64), 4)
        transferred.count(np.zeros(4, dtype=np.int64), 4)
    nodes = np.array([0, 0, 1, 2])
    np.testing.assert_allclose(explore.epsilon(0, nodes), [0.05, 0.05, 1.0, 1.0])
    np.testing.assert_allclose(transferred.epsilon(0, nodes), [0.05, 0.05, 0.6, 0.6])
    explore.count(nodes, 8)  # action repeat: 8 env steps over 4 sub-envs, 2 each
    assert explore.spent is not None and explore.spent.tolist() == [104.0, 2.0, 2.0]
    np.testing.assert_allclose(explore.epsilon(0, nodes)[2:], 1.0 + 0.02 * (0.05 - 1.0))


def test_without_the_option_every_sub_env_has_the_tasks_epsilon():
    config = DQNConfig(eps_decay=100)
    explore = Exploration(config, 3, False)
    explore.count(np.array([0, 1, 2]), 3)
    assert explore.spent is None
    assert explore.epsilon(50, np.array([0, 1, 2])) == epsilon(config, 50, False)


def test_training_explores_by_node_deterministically():
    """With eps_by_node every sub-env's ε is at least the task's (no node has more interactions than the
    task), strictly more once an event moves a sub-env to a later node; the curve records their mean, and
    the same job gives the same numbers."""
    config = dataclasses.replace(TINY, eps_by_node=True, eps_decay=1_200)
    a, b = train_task(_job(config)), train_task(_job(config))
    assert a.result.numbers() == b.result.numbers()
    plain = train_task(_job(dataclasses.replace(config, eps_by_node=False)))
    by_node = [p.epsilon for p in a.result.curve]
    task = [p.epsilon for p in plain.result.curve]
    assert len(by_node) == len(task)
    assert all(x >= y - 1e-12 for x, y in zip(by_node, task, strict=True))
    assert any(x > y + 1e-3 for x, y in zip(by_node, task, strict=True))
    assert a.result.numbers() != plain.result.numbers()


def test_the_option_is_read_and_checked():
    assert DQNConfig().eps_by_node is False
    assert DQNConfig.from_options({"eps_by_node": "true"}).eps_by_node is True
    with pytest.raises(TrainingOptionError, match="eps_by_node"):
        DQNConfig.from_options({"eps_by_node": 2})
    ok = BASE.replace("training { ", "training { eps_by_node = true; ", 1)
    assert not [d for d in check_source(ok, "ok.agcl").diagnostics if d.severity == "error"]


# --- action repeat -----------------------------------------------------------------------------------------


def _surrogate(config: dict, num_envs: int, repeat: int, max_steps: int = 300):
    from runtime.envs import SURROGATE_ID, make_vec_env

    settings = {"max_steps": max_steps, "action_repeat": repeat}
    return make_vec_env(SURROGATE_ID, ROBOT_CLASSES, config, num_envs, 0, settings)


ROBOT_CLASSES = task_specs(compiled_plan("turtlebot"))["target"].classes
ROW = {"world_size.width": 3.0, "world_size.height": 2.0, "trees.env": 1}


def _scene(tree: tuple[float, float], pose: tuple[float, float, float]):
    from runtime.envs.continuous import Scene

    return Scene(np.array([tree], dtype=float), *pose, (0, 0))


def test_no_repeat_builds_the_env_itself():
    from runtime.envs import CRAFTING_ID, make_vec_env
    from runtime.envs.repeat import RepeatVecEnv

    spec = task_specs(compiled_plan("tree_and_rock"))["target"]
    plain = make_vec_env(CRAFTING_ID, spec.classes, dict(spec.initial), 2, 0, dict(spec.settings))
    assert not isinstance(plain, RepeatVecEnv)
    wrapped = make_vec_env(
        CRAFTING_ID, spec.classes, dict(spec.initial), 2, 0, {**dict(spec.settings), "action_repeat": 3}
    )
    assert isinstance(wrapped, RepeatVecEnv) and wrapped.repeat == 3


def test_a_repeated_action_is_k_env_steps_and_ends_at_the_first_event():
    """Sub-env 0 breaks the tree in front of it on its first step (its repeat ends there: one event, one
    step, the steps the others took undone for it); sub-env 1 faces open floor and drives k = 3 steps, as
    three plain steps do."""
    from runtime.envs.robot import BREAK, FORWARD

    env, plain = _surrogate(ROW, 2, 3), _surrogate(ROW, 2, 1)
    for vec in (env.inner, plain):
        vec.reset()
        vec.load_scene(0, _scene((1.25, 1.0), (1.0, 1.0, 0.0)))  # the tree's surface 0.05 m ahead
        vec.load_scene(1, _scene((2.5, 1.7), (0.5, 0.5, 0.0)))
    out = env.step(np.array([BREAK, FORWARD]))
    first = plain.step(np.array([BREAK, FORWARD]))
    after_one = plain.state(0)
    for _ in range(2):
        last = plain.step(np.array([FORWARD, FORWARD]))  # sub-env 0's row is compared after one step only
    assert out.steps.tolist() == [1, 3]
    assert env.event_names[out.event[0]] == "collect trees" and out.event[1] == -1
    assert out.reward.tolist() == [-1.0, -3.0]
    np.testing.assert_array_equal(out.obs[0], first.obs[0])
    np.testing.assert_array_equal(out.obs[1], last.obs[1])
    assert env.inner.state(0)[1:] == after_one[1:]  # pose and inventory: one step's
    assert env.inner.state(1)[1] == plain.state(1)[1]
    assert env.inner._t.tolist() == [1, 3]


def test_a_repeat_stops_at_the_time_limit():
    from runtime.envs.robot import LEFT

    env = _surrogate(ROW, 1, 4, max_steps=5)
    env.reset()
    first = env.step(np.array([LEFT]))
    second = env.step(np.array([LEFT]))
    assert first.steps.tolist() == [4] and not first.truncated[0]
    assert second.steps.tolist() == [1] and second.truncated[0]
    assert env.inner._t.tolist() == [5]


def test_repeat_on_pybullet_matches_the_surrogate():
    """The PyBullet Turtlebot under action repeat (k = 4, a 30-step horizon): the same steps, events and
    poses as its surrogate, repeats ending early at events (trees in reach) and at the time limit."""
    from runtime.envs import TURTLEBOT_ID, make_vec_env
    from runtime.envs.continuous import Scene
    from runtime.envs.robot import BREAK, FORWARD

    spec = task_specs(compiled_plan("turtlebot"))["n4"]  # a rock and a tree
    settings = {**dict(spec.settings), "action_repeat": 4, "max_steps": 30}
    ids = (TURTLEBOT_ID, SURROGATE)
    envs = [make_vec_env(i, spec.classes, dict(spec.initial), 4, 5, settings) for i in ids]
    for e in envs:
        e.reset()
        for i, gap in enumerate((0.05, 0.3, 0.45, 0.9)):  # the tree ahead; the rock (placed first) aside
            objects = np.array([[1.0, 2.2], [1.0 + 0.2 + gap + 0.1, 1.0]])
            e.inner.load_scene(i, Scene(objects, 1.0, 1.0, 0.0, (0, 0)))
    rng = np.random.default_rng(0)
    plan = [np.full(4, BREAK), np.full(4, FORWARD), np.full(4, BREAK)]
    short = events = 0
    at_limit: dict[int, int] = {}  # sub-env → its step count when its first truncation came
    for k in range(20):
        actions = plan[k] if k < len(plan) else rng.integers(6, size=4)
        a, b = (e.step(actions) for e in envs)
        assert a.steps.tolist() == b.steps.tolist() and a.event.tolist() == b.event.tolist()
        for i in range(4):
            assert envs[0].inner.state(i)[1] == pytest.approx(envs[1].inner.state(i)[1], abs=1e-9)
        short += int((a.steps < 4).sum())
        events += int((a.event >= 0).sum())
        for i in np.flatnonzero(a.truncated).tolist():
            at_limit.setdefault(i, int(envs[0].inner._t[i]))
        if len(at_limit) == 4:
            break
    assert at_limit == {i: 30 for i in range(4)}  # no repeat stepped past the horizon
    assert events >= 2 and short >= events + 2  # repeats ended early at events and at the horizon
    envs[0].close()


SURROGATE = "agcl/TurtlebotSurrogate-v0"


def test_training_counts_env_steps_and_is_deterministic():
    """With action_repeat = 2 the loop counts env steps: the budget is spent in env steps (so about half the
    decisions), episodes last at most max_steps env steps, and the same job gives the same numbers."""
    spec = task_specs(compiled_plan("tree_and_rock"))["target"]
    settings = tuple(sorted({**dict(spec.settings), "action_repeat": 2}.items()))
    repeated = dataclasses.replace(spec, settings=settings)
    job = TaskJob(repeated, TINY, NEVER, 2_400, 0, None)
    a, b = train_task(job), train_task(job)
    assert a.result.numbers() == b.result.numbers()
    assert 2_400 <= a.result.interactions < 2_400 + 2 * TINY.num_envs
    default = train_task(_job(TINY))
    assert default.result.interactions == 2_400
    # the update ratio is per env step: as many gradient steps as without repeat, within one vectorised step
    assert abs(a.result.updates - default.result.updates) <= 2 * TINY.num_envs // TINY.interactions_per_update
    assert a.result.episodes <= default.result.episodes + 2 * TINY.num_envs


@pytest.mark.parametrize("value", [0, 2.5, -1, True, "2"])
def test_a_bad_action_repeat_is_refused(value):
    from runtime.envs import EnvironmentConfigError

    with pytest.raises(EnvironmentConfigError, match="action_repeat"):
        _surrogate(ROW, 1, value)


@pytest.mark.parametrize("env_id", ["agcl/Crafting-v0", SURROGATE])
def test_the_gymnasium_form_repeats_as_the_vectorised_form(env_id, tmp_path):
    """`gym.make` on a task with action_repeat = 3 steps, rewards, events and truncates as sub-env 0 of the
    vectorised env with the same seed under `RepeatVecEnv`, and says how many env steps each step took."""
    import json

    import gymnasium as gym

    from runtime.envs import make_vec_env
    from tests.runtime.compiled import write_plan

    example = "tree_and_rock" if env_id == "agcl/Crafting-v0" else "turtlebot"
    path = write_plan(example, tmp_path / "plan.json")
    data = json.loads(path.read_text())
    data["environment"]["id"] = env_id
    data["environment"]["settings"].update(action_repeat=3, max_steps=40)
    path.write_text(json.dumps(data))
    single = gym.make(env_id, plan=str(path), seed=7)
    spec = task_specs(compiled_plan(example))["target"]
    settings = {**dict(spec.settings), "action_repeat": 3, "max_steps": 40}
    vec = make_vec_env(env_id, spec.classes, dict(spec.initial), 1, 7, settings)
    obs, _ = single.reset()
    np.testing.assert_array_equal(obs, vec.reset()[0])
    rng = np.random.default_rng(1)
    steps, events, truncations = [], 0, 0
    for _ in range(60):
        action = int(rng.integers(vec.num_actions))
        obs, reward, terminated, truncated, info = single.step(action)
        out = vec.step(np.array([action]))
        np.testing.assert_array_equal(obs, out.obs[0])
        assert (reward, truncated, info["steps"]) == (
            float(out.reward[0]),
            bool(out.truncated[0]),
            out.steps[0],
        )
        assert info["event"] == (vec.event_names[out.event[0]] if out.event[0] >= 0 else None)
        assert not terminated
        steps.append(info["steps"])
        events += info["event"] is not None
        truncations += truncated
        if truncated:
            np.testing.assert_array_equal(single.reset()[0], vec.reset_where(np.array([True]))[0])
    assert 3 in steps and truncations >= 2  # whole repeats, and repeats cut at the horizon
    assert sum(steps) > 60
    single.close()


def test_agclc_check_accepts_the_setting():
    source = BASE.replace("{ max_steps = 150; }", "{ max_steps = 150; action_repeat = 4; }", 1)
    assert source != BASE
    assert not [d for d in check_source(source, "repeat.agcl").diagnostics if d.severity == "error"]
