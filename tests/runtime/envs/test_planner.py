"""The scripted expert: shortest paths to face a class, and the full pogo-stick recipe."""

from __future__ import annotations

import pytest

from runtime.envs.crafting import CraftingEnv
from runtime.envs.planner import expert_lengths, plan_to_face, pogo_stick_actions
from runtime.envs.world import CRAFT, FORWARD, LEFT

from .worlds import LAYOUT, TARGET, hand_world, world_config

TREE = LAYOUT.object_classes.index("trees") + 1


def test_plan_to_face_is_shortest():
    world = hand_world(7, 5, {(5, 1): "trees"}, (1, 3, 1))
    # the tree at (5, 1) is faced from (5, 2) heading north (6 actions) or from (4, 1) heading east (7)
    path = plan_to_face(world.grid, (world.x, world.y, world.heading), TREE)
    assert path == [FORWARD] * 4 + [LEFT, FORWARD]


def test_unreachable_class_gives_none():
    world = hand_world(7, 5, {}, (1, 3, 1))
    assert plan_to_face(world.grid, (world.x, world.y, world.heading), TREE) is None


def test_expert_crafts_on_the_target():
    env = CraftingEnv(LAYOUT, TARGET, max_steps=10_000, seed=9)
    env.reset()
    assert env.inventory == (0, 0, 0)
    actions = pogo_stick_actions(env)
    rock = LAYOUT.object_classes.index("rocks") + 1
    assert (int((env.grid == TREE).sum()), int((env.grid == rock).sum())) == (2, 1)  # 4 and 2 at the start
    assert env.inventory == (0, 0, 0) and actions[-1] == CRAFT  # what was collected went into the craft
    assert all(0 < n < 60 for n in expert_lengths(TARGET, range(5), LAYOUT))


def test_expert_refuses_an_impossible_world():
    env = CraftingEnv(LAYOUT, world_config(8, 8, trees=2, crafting_table=1), seed=0)
    env.reset()
    with pytest.raises(RuntimeError, match="rocks"):
        pogo_stick_actions(env)
