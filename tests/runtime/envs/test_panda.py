"""agcl/PandaPickPlace-v0: gymnasium conformance, seeding, the grasp and place rules, a scripted controller
through the example's product, the arm following the gripper, and the settings (the goal tolerances too)."""

from __future__ import annotations

import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from agcl_dsl.frontend import load_model
from agcl_dsl.ltlf.construct import to_dfa
from agcl_dsl.plan import PlanProposition, plan_classes
from runtime.envs import PANDA_ID, EnvironmentConfigError, make_vec_env
from runtime.envs.controllers import panda_action
from runtime.envs.panda import (
    BOX_X,
    CLOSE,
    EVENTS,
    HALF,
    OPEN,
    OPEN_WIDTH,
    STEP,
    TARGET_CLASSES,
    TARGET_CONFIG,
    PandaLayout,
    PandaPickPlaceEnv,
    PandaPickPlaceVecEnv,
    PandaScene,
)
from runtime.product import ProductVecEnv

from .restore import RESTORED, acted, check_restore

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "panda.agcl"
SMALL = {"world_size.length": 20.0, "world_size.width": 20.0, "world_size.height": 20.0, "objects.count": 1}
UP, DOWN = 4, 5


def _scene(cubes, goal, gripper) -> PandaScene:
    return PandaScene(
        np.array(cubes, dtype=float).reshape(-1, 3), np.array(goal, float), np.array(gripper, float)
    )


def test_check_env_and_gym_make_without_arguments():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(PandaPickPlaceEnv(seed=0), skip_render_check=True)
        check_env(PandaPickPlaceEnv(PandaLayout(2), SMALL, seed=1), skip_render_check=True)
    env = gym.make(PANDA_ID)
    obs, _ = env.reset(seed=0)
    state = env.unwrapped.state()
    assert obs.shape == (15,) and state["objects"].shape == (3, 3)  # the paper's target: 3 objects
    assert np.allclose(obs[-3:], 0.5) and env.unwrapped._vec.max_steps == 100
    assert env.action_space.n == 8 and env.unwrapped.event_names == ("reach", "pick", "place")
    env.close()


def test_seeded_resets_are_reproducible_and_sub_envs_match_single_envs():
    a, b = PandaPickPlaceEnv(seed=3), PandaPickPlaceEnv(seed=4)
    first = a.reset(seed=7)[0]
    np.testing.assert_array_equal(first, b.reset(seed=7)[0])
    assert not np.array_equal(first, a.reset()[0])
    vec = PandaPickPlaceVecEnv(PandaLayout(), TARGET_CONFIG, 3, 5, max_steps=20)
    single = PandaPickPlaceEnv(max_steps=20, seed=5, stream=1)
    np.testing.assert_array_equal(vec.reset()[1], single.reset()[0])
    for a_ in np.random.default_rng(0).integers(8, size=60):
        out = vec.step(np.full(3, a_))
        obs, reward, _, truncated, info = single.step(a_)
        np.testing.assert_array_equal(out.obs[1], obs)
        assert info["event"] == (EVENTS[out.event[1]] if out.event[1] >= 0 else None)
        if truncated:
            np.testing.assert_array_equal(vec.reset_where(out.truncated)[1], single.reset()[0])


def test_grasp_needs_an_open_gripper_at_the_cube_and_place_needs_the_goal_on_the_table():
    env = PandaPickPlaceEnv(PandaLayout(1), SMALL, seed=0)
    cube, goal = [0.40, 0.0, HALF], [0.50, 0.05, HALF]
    env.reset(options={"scene": _scene([cube], goal, [0.40, 0.0, HALF + 3 * STEP])})
    assert env.step(CLOSE)[4]["event"] is None and env.state()["width"] == 0.0  # too high: closes empty
    assert env.step(DOWN)[4]["event"] is None  # 6 cm above the cube's centre
    assert env.step(DOWN)[4]["event"] == "reach"  # 3 cm: inside the reach ball
    assert env.step(DOWN)[4]["event"] is None  # still inside: reach fires on entering
    assert env.step(CLOSE)[4]["event"] is None  # closed empty: no grasp until reopened
    assert env.step(OPEN)[4]["event"] is None
    _, _, _, _, info = env.step(CLOSE)
    assert info["event"] == "pick" and env.state()["held"] == 0 and env.state()["width"] == 0.04
    env.step(UP)
    assert env.state()["objects"][0] == pytest.approx(env.state()["gripper"])  # the cube follows
    assert env.step(OPEN)[4]["event"] is None  # released in the air: it drops, no place
    assert env.state()["objects"][0][2] == HALF and env.state()["held"] == -1
    env.reset(options={"scene": _scene([cube], goal, [0.40, 0.0, HALF])})
    assert env.step(CLOSE)[4]["event"] == "pick"
    for a in (UP, 0, 0, 0, 2, DOWN):  # over the goal (3 cm steps: 1 cm off in x, 1 cm in y) and down
        env.step(a)
    assert env.step(OPEN)[4]["event"] == "place"


def _example():
    model = load_model(EXAMPLE)
    classes = plan_classes(model)
    props = tuple(PlanProposition(p.name, p.event) for p in model.propositions)
    return model, classes, props, to_dfa(model.objective)


def _scripted_run(seed, settings=()):
    """The scripted controller through the example's product on the target (the example's settings and
    `settings`): the last step, the events fired, the arm's errors."""
    model, classes, props, dfa = _example()
    env = make_vec_env(
        PANDA_ID, classes, TARGET_CONFIG, 1, seed, {**model.environment.settings_dict(), **dict(settings)}
    )
    product = ProductVecEnv(env, dfa, dfa.accepting, props, 1000.0, True)
    product.reset()
    events, errors = [], []
    for _ in range(100):
        out = product.step(np.array([panda_action(env.state(0))]))
        errors.append(env.arm_error(0))
        if out.event[0] >= 0:
            events.append(EVENTS[out.event[0]])
        if out.done[0]:
            break
    return out, events, errors


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_a_scripted_controller_reaches_picks_and_places_on_the_target(seed):
    out, events, errors = _scripted_run(seed)
    assert out.success[0] and out.reward[0] == 999.0
    assert events == ["reach", "pick", "place"]
    assert np.mean(errors) < 0.01  # the arm's grasp frame follows the commanded gripper (IK)


LOOSE = {"reach_radius": 5, "grasp_tolerance": 5, "place_tolerance": 5.0}  # panda-gym's 5 cm


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_scripted_controller_completes_the_target_under_loosened_tolerances(seed):
    out, events, _ = _scripted_run(seed, LOOSE)
    assert out.success[0] and out.reward[0] == 999.0
    assert events[-2:] == ["pick", "place"] and "reach" in events[:-2]


def test_settings_and_bad_worlds():
    env = make_vec_env(PANDA_ID, TARGET_CLASSES, SMALL, 2, 0, {"max_objects": 1, "max_steps": 7})
    assert (env.observation_size, env.max_steps, env.num_actions) == (15, 7, 8)
    with pytest.raises(EnvironmentConfigError, match="no setting 'friction'"):
        make_vec_env(PANDA_ID, TARGET_CLASSES, SMALL, 1, 0, {"friction": 1.0})
    with pytest.raises(EnvironmentConfigError, match="at most 16 cubes"):
        make_vec_env(
            PANDA_ID, TARGET_CLASSES, TARGET_CONFIG | {"objects.count": 17}, 1, 0, {"max_objects": 1}
        )
    with pytest.raises(EnvironmentConfigError, match="between 5 and 60 cm"):
        make_vec_env(PANDA_ID, TARGET_CLASSES, SMALL | {"world_size.height": 2.0}, 1, 0, {})
    with pytest.raises(EnvironmentConfigError, match="needs a class 'objects'"):
        make_vec_env(PANDA_ID, TARGET_CLASSES[:1], SMALL, 1, 0, {})


@pytest.mark.parametrize("slots", [1, 2, 3, 4])
def test_the_slots_hold_the_nearest_cubes_nearest_first(slots):
    """3 cubes, `slots` slots: the nearest min(3, slots) cubes' offsets by distance, the rest zero; with one
    slot the observation has the same size and meaning whatever the count (a held cube comes first)."""
    env = make_vec_env(PANDA_ID, TARGET_CLASSES, TARGET_CONFIG, 2, 3, {"max_objects": slots})
    obs = env.reset()
    rng = np.random.default_rng(0)
    for _ in range(40):
        for i in range(2):
            state = env.state(i)
            offsets = state["objects"] - state["gripper"]
            nearest = offsets[np.argsort(np.linalg.norm(offsets, axis=1), kind="stable")][:slots]
            got = obs[i, 5 : 5 + 4 * slots].reshape(slots, 4)
            seen = min(3, slots)
            np.testing.assert_allclose(got[:seen, :3], nearest, atol=1e-6)
            assert (got[:seen, 3] == 1).all() and (got[seen:] == 0).all()
            if state["held"] >= 0:
                np.testing.assert_allclose(got[0, :3], 0.0, atol=1e-6)
        obs = env.step(rng.integers(8, size=2)).obs
        assert obs.shape == (2, 4 * slots + 11)


def test_observation_stays_in_its_space_and_the_gripper_in_the_box():
    env = PandaPickPlaceEnv(seed=2)
    obs, _ = env.reset()
    for a in np.random.default_rng(1).integers(8, size=300):
        obs, _, _, truncated, _ = env.step(a)
        assert env.observation_space.contains(obs)
        g = env.state()["gripper"]
        assert (g >= env._vec.spec.low - 1e-9).all() and (g <= env._vec.spec.high + 1e-9).all()
        assert env.state()["width"] in (0.0, 0.04, OPEN_WIDTH)
        if truncated:
            env.reset()


def test_restore_gives_the_snapshot_observation_and_the_same_future():
    """Mid-episode (cubes moved or held), new scenes, then a restore: the same observation and the same steps
    (the arm's joints are restored too: the next inverse-kinematics call starts from them)."""
    env = PandaPickPlaceVecEnv(PandaLayout(), TARGET_CONFIG, 4, 2, max_steps=80)
    unstarted = env.snapshot()
    rng = np.random.default_rng(2)

    def act():  # the scripted controller with some random actions
        return np.array(
            [panda_action(env.state(i)) if rng.random() > 0.2 else int(rng.integers(8)) for i in range(4)]
        )

    env.reset()
    for _ in range(25):
        obs = env.step(act()).obs
    snap = env.snapshot()
    actions, first = acted(env, act, 70)
    arm = [env.arm_error(i) for i in range(4)]
    check_restore(env, snap, obs, actions, first, UP)
    assert EVENTS.index("pick") in {int(e) for *_, event in first for e in event if e >= 0}
    assert [env.arm_error(i) for i in range(4)] == arm  # the arm's pose too, not only the commanded state
    with pytest.raises(ValueError, match="before these sub-envs were reset"):
        env.restore_where(RESTORED, unstarted)


def test_the_goal_rule_is_the_cube_held_and_every_cube_within_the_place_tolerance():
    env = PandaPickPlaceVecEnv(PandaLayout(1), SMALL, 1, 0)
    env.reset()
    cube = env.state(0)["objects"][0]
    env.load_scene(0, _scene([cube], [BOX_X, 0.0, HALF], cube))  # the gripper at the cube
    assert env.step(np.array([CLOSE])).event[0] == EVENTS.index("pick")
    goal = env.goal_of(env.snapshot())
    np.testing.assert_array_equal(goal[0, :1], [1.0])  # holding cube 0
    np.testing.assert_allclose(goal[0, 1:], env.state(0)["objects"][0], atol=1e-6)
    assert env.goal_reached(goal, goal).all()
    reached = []
    for action in (UP, UP, DOWN, DOWN, OPEN):  # 3 cm, 6 cm, 3 cm, back; then let go where it was
        env.step(np.array([action]))
        reached.append(bool(env.goal_reached(env.goal_of(env.snapshot()), goal)[0]))
    assert reached == [True, False, True, True, False]  # after OPEN: the same place, but no cube held


TOLERANCE_KEYS = ("reach_radius", "grasp_tolerance", "place_tolerance")
DEFAULTS = {"reach_radius": 4, "grasp_tolerance": 2, "place_tolerance": 4}


def test_the_default_tolerances_given_explicitly_change_nothing():
    assert PandaLayout.from_classes(TARGET_CLASSES, DEFAULTS) == PandaLayout()
    envs = [make_vec_env(PANDA_ID, TARGET_CLASSES, TARGET_CONFIG, 3, 4, s) for s in ({}, DEFAULTS)]
    np.testing.assert_array_equal(envs[0].reset(), envs[1].reset())
    rng = np.random.default_rng(3)
    fired = set()
    for _ in range(200):  # the scripted controller with random actions: every event fires
        a = [panda_action(envs[0].state(i)) if rng.random() > 0.3 else int(rng.integers(8)) for i in range(3)]
        plain, explicit = (env.step(np.array(a)) for env in envs)
        for field in ("obs", "reward", "truncated", "event"):
            np.testing.assert_array_equal(getattr(plain, field), getattr(explicit, field))
        fired |= {int(e) for e in plain.event if e >= 0}
        for env in envs:
            env.reset_where(plain.truncated)
    assert fired == {0, 1, 2}
    assert envs[0].goal_rule == envs[1].goal_rule == "the cube held and every cube's centre within 4 cm"


def _small(settings, scene):
    """A one-cube 20 cm world with `settings`, put in `scene`."""
    env = make_vec_env(PANDA_ID, TARGET_CLASSES, SMALL, 1, 0, {"max_objects": 1, **settings})
    env.reset()
    env.load_scene(0, scene)
    return env


def _event(env, action):
    e = int(env.step(np.array([action])).event[0])
    return EVENTS[e] if e >= 0 else None


CUBE = [0.40, 0.0, HALF]


@pytest.mark.parametrize(("settings", "picks"), [({}, False), ({"grasp_tolerance": 3.5}, True)])
def test_grasp_tolerance_sets_how_far_off_a_cube_can_be_picked(settings, picks):
    env = _small(settings, _scene([CUBE], [0.50, 0.05, HALF], [0.43, 0.0, HALF]))  # 3 cm off in x
    assert _event(env, CLOSE) == ("pick" if picks else None)
    assert env.state(0)["held"] == (0 if picks else -1)


@pytest.mark.parametrize(("settings", "reaches"), [({}, False), ({"reach_radius": 7}, True)])
def test_reach_radius_sets_the_reach_ball(settings, reaches):
    env = _small(settings, _scene([CUBE], [0.50, 0.05, HALF], [0.40, 0.0, HALF + 3 * STEP]))  # 9 cm above
    assert _event(env, DOWN) == ("reach" if reaches else None)  # 6 cm above the cube's centre
    assert _event(env, DOWN) == (None if reaches else "reach")  # 3 cm: inside either ball


@pytest.mark.parametrize(("settings", "places"), [({}, False), ({"place_tolerance": 6.5}, True)])
def test_place_tolerance_sets_the_goal_distance_and_the_saved_state_rule(settings, places):
    env = _small(settings, _scene([CUBE], [0.46, 0.0, HALF], CUBE))  # the goal 6 cm from the cube
    assert _event(env, CLOSE) == "pick"
    assert _event(env, OPEN) == ("place" if places else None)
    cm = 6.5 if places else 4
    assert env.goal_rule == f"the cube held and every cube's centre within {cm:g} cm"
    goal = env.goal_of(env.snapshot())
    env.load_scene(0, _scene([[0.46, 0.0, HALF]], [0.50, 0.05, HALF], [0.46, 0.0, HALF + 2 * STEP]))
    assert bool(env.goal_reached(env.goal_of(env.snapshot()), goal)[0]) == places  # the cube 6 cm off


def test_the_gripper_starts_outside_every_reach_ball_of_the_setting():
    env = make_vec_env(PANDA_ID, TARGET_CLASSES, TARGET_CONFIG, 4, 1, {"reach_radius": 15})
    for _ in range(10):
        env.reset_where(np.ones(4, dtype=bool))
        for i in range(4):
            s = env.state(i)
            assert (np.linalg.norm(s["objects"] - s["gripper"], axis=1) > 0.15).all()


@pytest.mark.parametrize("key", TOLERANCE_KEYS)
@pytest.mark.parametrize("value", [0, -1, 25, 20.5, "x", True, float("nan"), float("inf")])
def test_a_bad_tolerance_is_refused_naming_the_setting(key, value):
    with pytest.raises(EnvironmentConfigError, match=f"{key} must be a number of cm, above 0 and at most 20"):
        make_vec_env(PANDA_ID, TARGET_CLASSES, TARGET_CONFIG, 1, 0, {key: value})


@pytest.mark.parametrize("key", TOLERANCE_KEYS)
def test_tolerances_up_to_20_cm_are_accepted_in_metres(key):
    layout = PandaLayout.from_classes(TARGET_CLASSES, {key: 20})
    assert getattr(layout, key.split("_")[0]) == 0.2
