"""runtime.hindsight: a failed Panda episode's relabelled copy is the episode the env runs with its goal moved
to where the cube was let go; no copy where nothing changes; refusals; determinism of a run with it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from agcl_dsl.ltlf.construct import to_dfa
from agcl_dsl.ltlf.formula import And, Atom, Eventually
from agcl_dsl.plan import PlanProposition
from runtime.dqn import DQNConfig, ReplayBuffer
from runtime.envs.panda import BOX_X, CLOSE, HALF, OPEN, STEP, PandaLayout, PandaPickPlaceVecEnv, PandaScene
from runtime.hindsight import Hindsight, HindsightError
from runtime.product import ProductVecEnv
from runtime.schedule import task_specs
from runtime.shaping import DistanceShaping
from runtime.train import TaskJob, make_product_env, train_task

from .compiled import compiled_plan

SMALL = {"world_size.length": 20.0, "world_size.width": 20.0, "world_size.height": 20.0, "objects.count": 1}
PROPS = (PlanProposition("g", "reach"), PlanProposition("p", "pick"), PlanProposition("q", "place"))
UP, DOWN, MINUS_Y = 4, 5, 3
# down (reach), down, pick, lift, 2 steps away from the goal, down, let go on the table, then wander
ACTIONS = [DOWN, DOWN, CLOSE, UP, MINUS_Y, MINUS_Y, DOWN, OPEN, UP, UP, 0, 1]
RELEASE = ACTIONS.index(OPEN)
GOAL_REWARD = 1000.0


def _scene(goal) -> PandaScene:
    return PandaScene(
        np.array([[0.40, 0.0, HALF]]), np.array(goal, dtype=float), np.array([0.40, 0.0, HALF + 2 * STEP])
    )


PICK_PLACE = Eventually(And(Atom("g"), Eventually(And(Atom("p"), Eventually(Atom("q"))))))
PICK = Eventually(And(Atom("g"), Eventually(Atom("p"))))


def _product(objective=PICK_PLACE) -> tuple[ProductVecEnv, PandaPickPlaceVecEnv]:
    dfa = to_dfa(objective)
    env = PandaPickPlaceVecEnv(PandaLayout(1), SMALL, 1, 0, max_steps=len(ACTIONS))
    return ProductVecEnv(env, dfa, dfa.accepting, PROPS, GOAL_REWARD, True), env


def _episode(product, env, goal, hindsight=None, buffer=None, actions=ACTIONS):
    """`actions` from `_scene(goal)`: per step (obs, next_obs, reward, terminated, event)."""
    product.reset()
    dfa = getattr(product, "product", product).dfa  # a shaped product's own
    one_hot = np.zeros(dfa.num_states, dtype=np.float32)
    one_hot[dfa.initial] = 1.0
    obs = np.concatenate([env.load_scene(0, _scene(goal))[0], one_hot])[None, :]
    steps = []
    for a in actions:
        out = product.step(np.array([a]))
        if hindsight is not None:
            hindsight.record(obs, np.array([a]), out, buffer)
        steps.append(
            (obs[0], out.next_obs[0], float(out.reward[0]), bool(out.terminated[0]), int(out.event[0]))
        )
        obs = out.obs
        if out.done[0]:
            break
    return steps


def _gripper(obs: np.ndarray) -> np.ndarray:
    """The gripper's position (base frame) an observation gives (its first columns: from the box's floor)."""
    return obs[:3].astype(float) + np.array([BOX_X, 0.0, 0.0])


def _rows(buffer: ReplayBuffer):
    o = buffer.obs_size
    rows = buffer._rows[: buffer.size]
    return rows[:, :o], rows[:, o : 2 * o], rows[:, 2 * o], rows[:, 2 * o + 1], rows[:, 2 * o + 2]


def test_a_failed_episodes_copy_is_the_episode_with_the_goal_where_the_cube_was_let_go():
    product, env = _product()
    hindsight = Hindsight(product, gamma=0.98, n_step=1, reward_scale=1.0)
    buffer = ReplayBuffer(100, product.observation_size)
    steps = _episode(product, env, [0.50, 0.05, HALF], hindsight, buffer)
    assert len(steps) == len(ACTIONS) and not any(s[3] for s in steps)  # it failed: let go off the goal
    assert [s[4] for s in steps][: RELEASE + 1] == [0, -1, 1, -1, -1, -1, -1, -1]  # reach, pick, no place
    released = _gripper(steps[RELEASE][1])  # where the cube was let go (the env has reset since)
    assert hindsight.episodes == 1 and buffer.size == RELEASE + 1  # the copy ends at its place
    # the same actions with the goal where the cube was let go: the env's own episode, which succeeds there
    moved = _episode(*_product(), released)
    assert len(moved) == RELEASE + 1 and moved[-1][4] == 2 and moved[-1][3]
    obs, nxt, action, reward, terminated = _rows(buffer)
    np.testing.assert_allclose(obs, np.stack([s[0] for s in moved]), atol=1e-6)
    np.testing.assert_allclose(nxt, np.stack([s[1] for s in moved]), atol=1e-6)
    np.testing.assert_array_equal(action, ACTIONS[: RELEASE + 1])
    np.testing.assert_array_equal(reward, [s[2] for s in moved])
    assert reward[-1] == GOAL_REWARD - 1 and terminated.tolist() == [0.0] * RELEASE + [1.0]


def test_no_copy_without_a_release_on_the_table_or_where_the_dfa_does_not_read_the_goal():
    product, env = _product()
    hindsight = Hindsight(product, gamma=0.98, n_step=1, reward_scale=1.0)
    buffer = ReplayBuffer(100, product.observation_size)
    in_the_air = [UP if i == RELEASE - 1 else a for i, a in enumerate(ACTIONS)]  # up, not down: let go high
    _episode(product, env, [0.50, 0.05, HALF], hindsight, buffer, in_the_air)
    assert hindsight.episodes == 0 and buffer.size == 0
    product, env = _product(PICK)  # a source task of reach then pick: no place in its DFA
    hindsight = Hindsight(product, gamma=0.98, n_step=1, reward_scale=1.0)
    steps = _episode(product, env, [0.50, 0.05, HALF], hindsight, buffer)
    assert steps[-1][3] and hindsight.episodes == 0 and buffer.size == 0  # it succeeded at the pick


def test_a_shaped_copy_carries_the_shaping_terms_of_its_relabelled_path():
    plain, env = _product()
    shaped = DistanceShaping(0.98).wrap(plain)
    hindsight = Hindsight(shaped, gamma=0.98, n_step=1, reward_scale=0.5)
    buffer = ReplayBuffer(100, shaped.observation_size)
    steps = _episode(shaped, env, [0.50, 0.05, HALF], hindsight, buffer)
    released = _gripper(steps[RELEASE][1])
    moved_plain, moved_env = _product()
    moved = _episode(DistanceShaping(0.98).wrap(moved_plain), moved_env, released)
    np.testing.assert_allclose(_rows(buffer)[3], 0.5 * np.array([s[2] for s in moved]), rtol=1e-6)


@pytest.mark.parametrize(("example", "settings"), [("tree_and_rock", {}), ("panda", {"action_repeat": 2})])
def test_hindsight_is_refused_without_a_movable_goal_or_with_action_repeat(example, settings):
    spec = task_specs(compiled_plan(example))["target"]
    spec = dataclasses.replace(spec, settings=tuple({**dict(spec.settings), **settings}.items()))
    with pytest.raises(HindsightError) as err:
        Hindsight(make_product_env(spec, 2, 0), 0.98, 1, 1.0)
    assert err.value.code == "E215" and "movable goal" in err.value.message


def test_a_run_with_hindsight_stores_copies_and_gives_the_same_numbers_per_seed():
    plan = compiled_plan("panda")
    tiny = {f"world_size.{side}": 10.0 for side in ("length", "width", "height")} | {"objects.count": 1}
    spec = dataclasses.replace(task_specs(plan)["n3"], initial=tuple(tiny.items()))  # picks come by chance
    config = DQNConfig(hindsight=True, num_envs=4, learning_starts=200, batch_size=32, hidden=(32,))
    job = TaskJob(spec, config, plan.training.source_threshold, 2_000, seed=3, init=None)
    first, second = train_task(job).result, train_task(job).result
    assert first.numbers() == second.numbers() and first.relabelled_episodes > 0
    plain = train_task(dataclasses.replace(job, config=dataclasses.replace(config, hindsight=False))).result
    assert plain.relabelled_episodes == 0 and plain.numbers() != first.numbers()
