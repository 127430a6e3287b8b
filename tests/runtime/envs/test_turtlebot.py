"""The Turtlebot crafting world in PyBullet (agcl/Turtlebot-v0) and its kinematic surrogate
(agcl/TurtlebotSurrogate-v0): gymnasium conformance, seeding, exact beams, motion, events, scene sampling, a
scripted controller through the pogo-stick product, and the two firing the same events on the same runs."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from agcl_dsl.frontend import load_model
from agcl_dsl.ltlf.construct import to_dfa
from agcl_dsl.plan import PlanProposition, plan_classes
from runtime.envs import SURROGATE_ID, TURTLEBOT_ID, make_vec_env
from runtime.envs.bullet_turtlebot import TurtlebotEnv, TurtlebotVecEnv
from runtime.envs.continuous import OBJECT_RADIUS, ROBOT_RADIUS, SEPARATION, WALL_MARGIN, Scene, SceneSpec
from runtime.envs.continuous import sample_scene as sample
from runtime.envs.controllers import TurtlebotController
from runtime.envs.errors import EnvironmentConfigError
from runtime.envs.robot import BREAK, CRAFT, FORWARD, LEFT, RIGHT, TARGET_CONFIG
from runtime.envs.turtlebot import SurrogateTurtlebotEnv, SurrogateTurtlebotVecEnv
from runtime.envs.world import episode_rng
from runtime.product import ProductVecEnv

from .restore import RESTORED, acted, check_restore
from .worlds import LAYOUT, POGO_CLASSES

TARGET = {"world_size.width": 4.0, "world_size.height": 4.0, "trees.env": 4, "rocks.env": 2}
TARGET |= {"crafting_table.env": 1, "gems.env": 2}
WIDTH = LAYOUT.beam_width
EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "turtlebot.agcl"
KINDS = {  # id → (single env, vectorised env)
    TURTLEBOT_ID: (TurtlebotEnv, TurtlebotVecEnv),
    SURROGATE_ID: (SurrogateTurtlebotEnv, SurrogateTurtlebotVecEnv),
}


@pytest.fixture(params=sorted(KINDS))
def kind(request):
    return KINDS[request.param]


@pytest.fixture
def single(kind):
    return kind[0]


def _scene(objects: list[tuple[float, float]], pose=(1.0, 1.0, 0.0), inventory=(0, 0, 0)) -> Scene:
    return Scene(np.array(objects, dtype=float).reshape(-1, 2), *pose, inventory)


def _config(width: float, height: float, **counts: int) -> dict[str, float]:
    return {
        "world_size.width": width,
        "world_size.height": height,
        **{f"{k}.env": v for k, v in counts.items()},
    }


def _example():
    model = load_model(EXAMPLE)
    classes = plan_classes(model)
    props = tuple(PlanProposition(p.name, p.event) for p in model.propositions)
    return model, classes, props, to_dfa(model.objective)


def test_check_env_and_gymnasium_make(single):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(single(LAYOUT, TARGET, seed=0), skip_render_check=True)
        check_env(single(), skip_render_check=True)


@pytest.mark.parametrize("env_id", sorted(KINDS))
def test_gym_make_without_arguments_gives_the_paper_target(env_id):
    env = gym.make(env_id)
    obs, _ = env.reset(seed=3)
    centres, _, inventory = env.unwrapped.state()
    assert obs.shape == (8 * 4 + 2,) and len(centres) == 7 and inventory == (0, 0)
    assert env.unwrapped._vec.spec.width == 4.0 and env.unwrapped._vec.max_steps == 300
    env.close()


def test_make_vec_env_dispatches_by_id():
    env = make_vec_env(TURTLEBOT_ID, POGO_CLASSES, TARGET, 2, 0, {"goal_reward": 1000})
    assert isinstance(env, TurtlebotVecEnv) and env.max_steps == 300 and env.num_actions == 6
    surrogate = make_vec_env(SURROGATE_ID, POGO_CLASSES, TARGET, 2, 0, {"max_steps": 9})
    assert isinstance(surrogate, SurrogateTurtlebotVecEnv) and surrogate.max_steps == 9


def test_seeded_resets_are_reproducible(single):
    a, b = single(LAYOUT, TARGET, seed=5), single(LAYOUT, TARGET, seed=6)
    first = [a.reset(seed=11)[0] for _ in range(1)] + [a.reset()[0]]
    np.testing.assert_array_equal(first[0], a.reset(seed=11)[0])
    np.testing.assert_array_equal(first[1], a.reset()[0])
    np.testing.assert_array_equal(first[0], b.reset(seed=11)[0])
    assert not np.array_equal(first[0], first[1])


@pytest.mark.parametrize("seed", [0, 9])
def test_sub_env_i_equals_the_single_env_with_stream_i(kind, seed):
    single_class, vec_class = kind
    vec = vec_class(LAYOUT, TARGET, 3, seed, max_steps=30)
    single = single_class(LAYOUT, TARGET, max_steps=30, seed=seed, stream=2)
    np.testing.assert_array_equal(vec.reset()[2], single.reset()[0])
    for a in np.random.default_rng(seed).integers(6, size=120):
        out = vec.step(np.full(3, a))
        obs, reward, _, truncated, info = single.step(a)
        np.testing.assert_array_equal(out.obs[2], obs)
        assert (out.reward[2], out.truncated[2]) == (reward, truncated)
        assert info["event"] == (vec.event_names[out.event[2]] if out.event[2] >= 0 else None)
        if truncated:
            np.testing.assert_array_equal(vec.reset_where(out.truncated)[2], single.reset()[0])


def test_beams_read_step_over_gap_plus_step(single):
    env = single(LAYOUT, _config(3.0, 2.0, trees=1))
    obs, _ = env.reset(options={"scene": _scene([(1.5, 1.0)])})
    beams = obs[: 8 * WIDTH].reshape(8, WIDTH)
    assert beams[0, 0] == pytest.approx(
        0.1 / (0.5 - OBJECT_RADIUS - ROBOT_RADIUS + 0.1), abs=1e-5
    )  # the tree, ahead
    assert beams[2, 4] == pytest.approx(0.1 / (1.0 - ROBOT_RADIUS + 0.1), abs=1e-5)  # right: the wall y = 0
    assert beams[1, 4] == pytest.approx(0.1 / (math.sqrt(2) - ROBOT_RADIUS + 0.1), abs=1e-5)  # forward-right
    assert ((beams > 0).sum(axis=1) == 1).all()


def test_motion_is_blocked_by_objects_and_walls(single):
    env = single(LAYOUT, _config(3.0, 2.0, trees=1))
    env.reset(options={"scene": _scene([(1.55, 1.0)])})
    for _ in range(4):
        env.step(FORWARD)
    _, (x, y, heading), _ = env.state()
    assert (x, y, heading) == (pytest.approx(1.3), 1.0, 0.0)  # the fourth step would overlap the tree
    for _ in range(4):
        env.step(LEFT)
    for _ in range(20):
        env.step(FORWARD)
    _, (x, y, _), _ = env.state()
    assert y == pytest.approx(2.0 - ROBOT_RADIUS, abs=0.1) and y <= 2.0 - ROBOT_RADIUS


def test_break_and_craft_need_the_object_in_reach_and_in_front(single):
    config = _config(3.0, 2.0, trees=1, crafting_table=1)
    env = single(LAYOUT, config)
    env.reset(options={"scene": _scene([(1.25, 1.0), (1.0, 1.25)], inventory=(1, 1, 0))})  # gaps 0.05 m
    env.step(RIGHT)
    env.step(RIGHT)
    assert env.step(BREAK)[4]["event"] is None  # the tree is π/4 off the heading
    env.step(LEFT)
    env.step(LEFT)
    assert env.step(BREAK)[4]["event"] == "collect trees"
    centres, _, inventory = env.state()
    assert len(centres) == 1 and inventory == (2, 1, 0)
    assert env.step(CRAFT)[4]["event"] is None  # facing nothing
    for _ in range(4):
        env.step(LEFT)  # now facing the table at π/2
    assert env.step(CRAFT)[4]["event"] == "craft"
    assert env.state()[2] == (0, 0, 0)


@pytest.mark.parametrize(("gap", "event"), [(0.05, "collect trees"), (0.09, "collect trees"), (0.15, None)])
def test_break_reaches_only_nearby_objects(single, gap, event):
    env = single(LAYOUT, _config(3.0, 2.0, trees=1))
    env.reset(options={"scene": _scene([(1.0 + ROBOT_RADIUS + OBJECT_RADIUS + gap, 1.0)])})
    assert env.step(BREAK)[4]["event"] == event


def test_scene_sampling_keeps_margins_and_separation():
    spec = SceneSpec.from_config(LAYOUT, TARGET)
    for seed in range(5):
        scene = sample(episode_rng(seed, 0), spec)
        p = scene.positions
        assert p.shape == (9, 2)
        assert (
            (p >= WALL_MARGIN).all()
            and (p[:, 0] <= 4.0 - WALL_MARGIN).all()
            and (p[:, 1] <= 4.0 - WALL_MARGIN).all()
        )
        gaps = np.linalg.norm(p[:, None] - p[None, :], axis=2)[np.triu_indices(9, 1)]
        assert gaps.min() >= SEPARATION
        assert np.linalg.norm(p - [scene.x, scene.y], axis=1).min() >= ROBOT_RADIUS + OBJECT_RADIUS
    crowded = SceneSpec.from_config(LAYOUT, _config(2.0, 2.0, trees=4, rocks=2, crafting_table=1, gems=2))
    assert sample(episode_rng(0, 0), crowded).positions.shape == (9, 2)
    with pytest.raises(EnvironmentConfigError, match="do not fit"):
        SceneSpec.from_config(LAYOUT, _config(1.0, 1.0, trees=4, rocks=2))


def test_product_rewards_a_scripted_pogo_stick():
    """examples/turtlebot.agcl with trees, a rock and the table in a row: drive until blocked and act."""
    model, classes, props, dfa = _example()
    config = _config(3.0, 2.0, trees=2, rocks=1, crafting_table=1)
    settings = model.environment.settings_dict()
    settings.pop("action_repeat")  # the script counts single env steps; repeat: test_exploration.py
    env = make_vec_env(TURTLEBOT_ID, classes, config, 1, 0, settings)
    product = ProductVecEnv(env, dfa, dfa.accepting, props, 1000.0, True)
    product.reset()
    row = [(0.55, 1.0), (0.85, 1.0), (1.15, 1.0), (1.45, 1.0)]  # tree, tree, rock, table
    env.load_scene(0, _scene(row, pose=(0.2, 1.0, 0.0), inventory=(0, 0)))
    rewards = []
    for final in (BREAK, BREAK, BREAK, CRAFT):
        while True:
            before = env.state(0)[1]
            out = product.step(np.array([FORWARD]))
            rewards.append(out.reward[0])
            if env.state(0)[1] == before:
                break
        out = product.step(np.array([final]))
        rewards.append(out.reward[0])
        assert out.event[0] >= 0
    assert out.success[0] and out.terminated[0]
    assert rewards[-1] == 999.0 and all(r == -1.0 for r in rewards[:-1])


def _controlled_run(vec_class, seed: int, steps: int = 300):
    """The hand-written controller on the example's target through its product: events, poses, success."""
    model, classes, props, dfa = _example()
    env = vec_class(LAYOUT.from_classes(classes), TARGET_CONFIG, 1, seed, 300)
    product = ProductVecEnv(env, dfa, dfa.accepting, props, 1000.0, True)
    product.reset()
    controller = TurtlebotController(env)
    events, poses = [], []
    for _ in range(steps):
        out = product.step(np.array([controller.act()]))
        events.append(int(out.event[0]))
        poses.append(env.state(0)[1])
        if out.done[0]:
            return events, poses, bool(out.success[0])
    return events, poses, False


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_scripted_controller_completes_the_target_task(kind, seed):
    events, _, success = _controlled_run(kind[1], seed)
    assert success and len(events) < 300
    names = [LAYOUT.from_classes(_example()[1]).event_names[e] for e in events if e >= 0]
    assert sorted(names) == ["collect rocks", "collect trees", "collect trees", "craft"]
    assert names[-1] == "craft"


@pytest.mark.parametrize("seed", [0, 3])
def test_the_surrogate_fires_the_same_events_as_pybullet(seed):
    """Same scripted runs (the controller, and random actions over resets) give the same events and poses;
    observations agree up to Bullet's ray precision."""
    a, b = _controlled_run(TurtlebotVecEnv, seed), _controlled_run(SurrogateTurtlebotVecEnv, seed)
    assert a[0] == b[0] and a[2] and b[2]
    np.testing.assert_allclose(a[1], b[1], atol=1e-9)
    bullet = TurtlebotVecEnv(LAYOUT, TARGET, 8, seed, max_steps=100)
    surrogate = SurrogateTurtlebotVecEnv(LAYOUT, TARGET, 8, seed, max_steps=100)
    agree = [np.isclose(bullet.reset(), surrogate.reset(), atol=0.05)]
    rng = np.random.default_rng(seed)
    fired = 0
    for _ in range(400):
        actions = rng.choice(6, size=8, p=[0.4, 0.1, 0.15, 0.15, 0.1, 0.1])
        x, y = bullet.step(actions), surrogate.step(actions)
        np.testing.assert_array_equal(x.event, y.event)
        np.testing.assert_allclose(bullet._pos, surrogate._pos, atol=1e-9)
        agree.append(np.isclose(x.obs, y.obs, atol=0.05))
        fired += int((x.event >= 0).sum())
        if x.truncated.any():
            bullet.reset_where(x.truncated)
            surrogate.reset_where(y.truncated)
    assert fired > 0
    # Bullet's ray-sphere casts are off by up to ~7 mm (a reading off by up to ~0.05 when near), and a
    # grazing ray may hit a sphere in one and miss it in the other
    assert np.mean(agree) > 0.995


@pytest.mark.parametrize("vec_class", [TurtlebotVecEnv, SurrogateTurtlebotVecEnv])
def test_restore_gives_the_snapshot_observation_and_the_same_future(vec_class):
    """Both worlds, through the shared code: a restore after new scenes gives back the observation and then
    exactly the same steps (PyBullet's bodies are put back too: the beams would differ otherwise)."""
    env = vec_class(LAYOUT.from_classes(_example()[1]), TARGET_CONFIG, 4, 5, max_steps=120)
    unstarted = env.snapshot()
    rng = np.random.default_rng(5)
    experts = [TurtlebotController(env, i) for i in range(4)]

    def act():  # the controller with some random actions: breaks and crafts happen, with detours
        return np.array([c.act() if rng.random() > 0.2 else int(rng.integers(6)) for c in experts])

    start_obs = env.reset()
    start = env.snapshot()
    for _ in range(60):  # mid-episode: objects broken, inventory held, the step counter running
        obs = env.step(act()).obs
    snap = env.snapshot()
    assert not snap.present.all() and snap.inventory.any()
    np.testing.assert_array_equal(env.goal_of(snap), snap.inventory.astype(np.float32))
    actions, first = acted(env, act, 80)  # runs past max_steps: truncation comes at the same step again
    check_restore(env, snap, obs, actions, first, LEFT)  # new scenes in some sub-envs meanwhile
    env.reset()  # new scenes with every object present, as in `start`: only the positions differ
    np.testing.assert_array_equal(env.restore_where(np.ones(4, dtype=bool), start), start_obs)
    with pytest.raises(ValueError, match="before these sub-envs were reset"):
        env.restore_where(RESTORED, unstarted)
