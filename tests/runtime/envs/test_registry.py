"""make_vec_env: dispatch by id, settings, and the errors a bad plan gets."""

from __future__ import annotations

import inspect

import gymnasium as gym
import numpy as np
import pytest

import runtime.envs
from agcl_dsl.environments import DEFAULT_STEP_REWARD, ENVIRONMENTS
from runtime.envs import (
    CRAFTING_ID,
    ENVS,
    KNOWN_ENVIRONMENTS,
    PANDA_ID,
    SURROGATE_ID,
    TURTLEBOT_ID,
    EnvironmentConfigError,
    UnknownEnvironment,
    make_vec_env,
)
from runtime.envs.crafting import CraftingLayout, CraftingVecEnv

from .worlds import POGO_CLASSES, TARGET


def test_builds_the_crafting_vec_env_with_settings():
    settings = {"max_steps": 7, "step_reward": -0.5, "goal_reward": 1000, "recipe.trees": 3}
    env = make_vec_env(CRAFTING_ID, POGO_CLASSES, TARGET, 4, 0, settings)
    assert isinstance(env, CraftingVecEnv)
    assert (env.num_envs, env.num_actions, env.max_steps) == (4, 5, 7)
    assert env.layout.recipe == (("trees", 3),)
    env.reset()
    out = env.step(np.zeros(4, dtype=np.int64))
    assert out.reward.dtype == np.float32 and (out.reward == -0.5).all()
    assert out.obs.shape == (4, env.observation_size) and out.event.dtype == np.int16


def test_same_seed_same_worlds_other_seed_other_worlds():
    a, b, c = (make_vec_env(CRAFTING_ID, POGO_CLASSES, TARGET, 8, s, {}).reset() for s in (1, 1, 2))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_unknown_environment():
    with pytest.raises(UnknownEnvironment, match="'agcl/Maze-v9'") as info:
        make_vec_env("agcl/Maze-v9", POGO_CLASSES, TARGET, 1, 0, {})
    assert info.value.env_id == "agcl/Maze-v9" and CRAFTING_ID in str(info.value)


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"max_step": 150}, "no setting 'max_step'"),
        ({"max_steps": 0}, "positive integer"),
        ({"max_steps": 10.5}, "positive integer"),
        ({"step_reward": "low"}, "must be a number"),
        ({"max_steps": 10**400}, "too large a number"),
        ({"beam_encoding": "log"}, "beam_encoding must be one of"),
    ],
)
def test_bad_settings(settings, message):
    with pytest.raises(EnvironmentConfigError, match=message):
        make_vec_env(CRAFTING_ID, POGO_CLASSES, TARGET, 1, 0, settings)


def test_the_runtime_ships_what_the_language_catalogue_declares():
    assert set(KNOWN_ENVIRONMENTS) == set(ENVIRONMENTS) == set(ENVS)
    assert all(env_id in gym.registry for env_id in KNOWN_ENVIRONMENTS)


def test_the_reward_bound_reads_the_defaults_the_runtime_uses():
    """`agcl_dsl.rewards` judges unset settings by the catalogue's defaults, the runtime's own."""
    env = make_vec_env(CRAFTING_ID, POGO_CLASSES, TARGET, 1, 0, {})
    assert (env.max_steps, env.step_reward) == (ENVIRONMENTS[CRAFTING_ID].max_steps, DEFAULT_STEP_REWARD)


@pytest.mark.parametrize("env_id", sorted(ENVIRONMENTS))
def test_every_env_refuses_a_setting_it_does_not_declare(env_id):
    with pytest.raises(EnvironmentConfigError, match="no setting 'friction'") as info:
        make_vec_env(env_id, POGO_CLASSES, TARGET, 1, 0, {"friction": 0.5})
    assert ENVIRONMENTS[env_id].describe_settings() in str(info.value)


VEC_AND_SINGLE = {  # the classes of each id (the PyBullet ones imported when asked for)
    CRAFTING_ID: ("CraftingVecEnv", "CraftingEnv"),
    TURTLEBOT_ID: ("TurtlebotVecEnv", "TurtlebotEnv"),
    SURROGATE_ID: ("SurrogateTurtlebotVecEnv", "SurrogateTurtlebotEnv"),
    PANDA_ID: ("PandaPickPlaceVecEnv", "PandaPickPlaceEnv"),
}


@pytest.mark.parametrize("env_id", sorted(ENVIRONMENTS))
def test_an_env_built_without_max_steps_runs_the_catalogues_episode_length(env_id):
    """The catalogue states each id's default `max_steps` once: the vectorised class's default is read from
    it, and the single env, built directly without the keyword, leaves it to that default."""
    vec_name, single_name = VEC_AND_SINGLE[env_id]
    assert getattr(runtime.envs, vec_name).catalogue.max_steps == ENVIRONMENTS[env_id].max_steps
    single = getattr(runtime.envs, single_name)
    assert inspect.signature(single).parameters["max_steps"].default is None
    default = ENVIRONMENTS[env_id].max_steps
    if env_id == CRAFTING_ID:
        assert single(CraftingLayout.from_classes(POGO_CLASSES), TARGET).max_steps == default
    if env_id == SURROGATE_ID:  # no physics engine: cheap to build (the paper's target task)
        assert single()._vec.max_steps == default


@pytest.mark.parametrize("env_id", sorted(ENVIRONMENTS))
def test_an_env_built_without_step_reward_pays_the_catalogues_step_reward(env_id):
    """The catalogue states each id's default `step_reward` once: the vectorised class reads it from there,
    and the single env leaves it to that default."""
    vec_name, single_name = VEC_AND_SINGLE[env_id]
    assert getattr(runtime.envs, vec_name).catalogue.step_reward == ENVIRONMENTS[env_id].step_reward
    single = getattr(runtime.envs, single_name)
    assert inspect.signature(single).parameters["step_reward"].default is None
    if env_id == CRAFTING_ID:
        env = single(CraftingLayout.from_classes(POGO_CLASSES), TARGET)
        assert env.step_reward == ENVIRONMENTS[env_id].step_reward
    if env_id == SURROGATE_ID:
        assert single()._vec.step_reward == ENVIRONMENTS[env_id].step_reward
