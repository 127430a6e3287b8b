"""bench/scripted_ceiling.py and `runtime.envs.controllers.TaskController`: the scripted controllers reach the
goal of every task of the shipped robot plans (PyBullet worlds, a few seeds, short), steered by the DFA."""

from __future__ import annotations

import dataclasses

import pytest

from bench.scripted_ceiling import scripted_ceiling
from runtime.envs.controllers import TaskController, wanted_events
from runtime.schedule import task_specs
from runtime.train import make_product_env
from tests.runtime.compiled import compiled_plan


@pytest.mark.parametrize("plan", ["turtlebot", "panda"])
@pytest.mark.parametrize("seed", [0, 1])
def test_the_scripted_controller_reaches_every_tasks_goal(plan, seed):
    specs = task_specs(compiled_plan(plan))
    assert len(specs) >= 4
    for vertex, spec in specs.items():
        ceiling = scripted_ceiling(spec, episodes=2, seed=seed, num_envs=2)
        assert ceiling.success == 1.0, vertex
        horizon = dict(spec.settings)["max_steps"]
        assert 0 < ceiling.mean_length <= ceiling.max_length <= horizon


def test_wanted_events_are_the_letters_one_step_closer_to_the_goal():
    spec = task_specs(compiled_plan("turtlebot"))["target"]
    env = make_product_env(spec, 1, 0)
    names = env.env.event_names
    initial = int(env.dfa_nodes[0])
    first = {names[e] for e in wanted_events(env.table, env.goal_distance, initial)}
    assert first == {"collect trees", "collect rocks"}  # either order of the recipe; never craft first
    goal = next(iter(env.accepting))
    assert wanted_events(env.table, env.goal_distance, goal) == frozenset()  # nothing is closer than 0


def test_the_controller_fires_only_the_events_its_task_needs():
    """The goal of the two-tree source (n5) in the target's world (4 trees, 2 rocks, a table): the controller
    collects two trees and no rock, though rocks are at times nearer (a rock leads away from that goal)."""
    specs = task_specs(compiled_plan("turtlebot"))
    spec = dataclasses.replace(specs["target"], accepting=specs["n5"].accepting)
    for seed in (0, 1, 2):
        env = make_product_env(spec, 1, seed)
        controller = TaskController(env)
        env.reset()
        events = []
        for _ in range(300):
            out = env.step(controller.act())
            if out.event[0] >= 0:
                events.append(env.env.event_names[out.event[0]])
            if out.done[0]:
                break
        assert out.success[0]
        assert events == ["collect trees", "collect trees"]
