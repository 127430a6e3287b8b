"""gym.make on every registered id: the target task without arguments, any task of a plan, check_env."""

from __future__ import annotations

from importlib import resources

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from agcl_dsl import environments
from agcl_dsl.diagnostics import UserError
from agcl_dsl.environments import ENVIRONMENTS, example_path
from agcl_dsl.frontend import load_model
from agcl_dsl.layout import CraftingLayout, WorldSpec
from agcl_dsl.plan import PlanError, plan_classes
from runtime.envs import CRAFTING_ID, ENVS, UnknownTask, make_env
from tests.runtime.compiled import EXAMPLES, compiled_plan, write_plan

REGISTERED = sorted(env_id for env_id in gym.registry if env_id.startswith("agcl/"))  # all of ours


def _first_obs(env: gym.Env, seed: int = 3) -> np.ndarray:
    return env.reset(seed=seed)[0]


def test_every_id_of_the_catalogue_is_registered():
    assert REGISTERED == sorted(ENVIRONMENTS) == sorted(ENVS)


@pytest.mark.filterwarnings("error")  # the checker's warnings too
@pytest.mark.parametrize("env_id", REGISTERED)
def test_check_env_passes_with_default_arguments(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize("env_id", REGISTERED)
def test_no_arguments_give_the_target_of_the_shipped_example(env_id):
    model = load_model(EXAMPLES / ENVIRONMENTS[env_id].example)
    kind = ENVS[env_id]
    classes = plan_classes(model)
    settings = model.environment.settings_dict()
    by_hand = kind.single(
        layout=kind.layout(classes, settings),
        config=dict(model.target.initial),
        max_steps=int(settings["max_steps"]),
        step_reward=float(settings["step_reward"]),
    )
    made = gym.make(env_id).unwrapped
    np.testing.assert_array_equal(_first_obs(made), _first_obs(by_hand))
    assert made.observation_space == by_hand.observation_space
    made.close()
    by_hand.close()


def test_the_crafting_default_is_the_pogo_stick_target():
    env = gym.make(CRAFTING_ID).unwrapped
    assert env.spec_world == WorldSpec(width=12, height=12, counts=(4, 2, 1), inventory=(0, 0))
    assert (env.max_steps, env.step_reward) == (150, -1.0)
    assert gym.make(CRAFTING_ID, max_steps=7).unwrapped.max_steps == 7  # keywords override the task


def test_any_task_of_a_plan(tmp_path):
    path = write_plan("tree_and_rock", tmp_path / "plan.json")
    plan = compiled_plan("tree_and_rock")
    layout = CraftingLayout.from_classes(plan.classes)
    worlds = set()
    for vertex in plan.curriculum.vertices:
        env = gym.make(CRAFTING_ID, plan=str(path), task=vertex.id).unwrapped
        assert env.spec_world == WorldSpec.from_config(layout, vertex.initial_dict())
        worlds.add(env.spec_world)
    assert len(worlds) > 1  # the tasks differ, so this tells them apart
    target = plan.curriculum.vertex("target").initial_dict()
    assert gym.make(CRAFTING_ID, plan=path).unwrapped.spec_world == WorldSpec.from_config(layout, target)


def test_an_unknown_task_lists_the_plan_s_tasks(tmp_path):
    path = write_plan("tree_and_rock", tmp_path / "plan.json")
    with pytest.raises(UnknownTask, match=r"no task 'n99' \(its tasks: n1, n2, n3, target\)") as info:
        gym.make(CRAFTING_ID, plan=path, task="n99")
    assert isinstance(info.value, UserError) and info.value.code == "E214" and str(path) in str(info.value)


def test_a_task_without_a_plan_and_a_missing_plan_are_user_errors(tmp_path):
    with pytest.raises(UnknownTask, match="give plan="):
        make_env(CRAFTING_ID, task="n1")
    with pytest.raises(PlanError, match="cannot read the plan") as info:
        gym.make(CRAFTING_ID, plan=tmp_path / "missing.json")
    assert info.value.code == "E201" and "missing.json" in str(info.value)


def test_every_catalogue_entry_names_an_example_for_its_domain():
    for env_id, entry in ENVIRONMENTS.items():
        model = load_model(example_path(env_id))
        assert ENVIRONMENTS[model.environment.id].settings == entry.settings, env_id


def test_an_installed_copy_of_the_examples_comes_first(tmp_path, monkeypatch):
    installed = tmp_path / "agcl_dsl"
    (installed / "examples").mkdir(parents=True)
    monkeypatch.setattr(resources, "files", lambda package: installed)
    assert environments.examples_dir() == installed / "examples"  # a wheel's copy
    assert example_path(CRAFTING_ID) == installed / "examples" / "pogo_stick.agcl"


@pytest.mark.parametrize("env_id", [i for i in REGISTERED if i != CRAFTING_ID])
def test_the_robot_classes_own_defaults_agree_with_the_example(env_id):
    """TurtlebotEnv() and PandaPickPlaceEnv() keep hand-written target defaults (runtime/envs/robot.py,
    panda.py); they must build the same task as the example gym.make reads."""
    own, made = ENVS[env_id].single(), gym.make(env_id).unwrapped
    np.testing.assert_array_equal(_first_obs(own), _first_obs(made))
    assert own.observation_space == made.observation_space
    own.close()
    made.close()
