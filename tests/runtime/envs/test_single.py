"""CraftingEnv: gymnasium conformance, exact beams, dynamics, events, truncation, fixed observation layout."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import runtime.envs  # noqa: F401  (registers agcl/Crafting-v0)
from runtime.envs.crafting import CraftingEnv, CraftingLayout
from runtime.envs.world import BREAK, CRAFT, FORWARD, LEFT, RIGHT

from .worlds import LAYOUT, POGO_CLASSES, TARGET, hand_world, world_config

D = 1 / math.sqrt(2)
WIDTH = LAYOUT.beam_width  # trees, rocks, crafting_table, gems, wall


def _beams(obs: np.ndarray) -> np.ndarray:
    return obs[: 8 * WIDTH].reshape(8, WIDTH)


@pytest.mark.parametrize("config", [TARGET, world_config(6, 6, trees=1)], ids=["target", "one tree"])
def test_check_env_passes(config):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings count as failures
        check_env(CraftingEnv(LAYOUT, config, seed=0), skip_render_check=True)


def test_gymnasium_make_builds_the_registered_env():
    env = gym.make("agcl/Crafting-v0", layout=LAYOUT, config=TARGET, seed=3)
    obs, info = env.reset(seed=3)
    assert obs.shape == (LAYOUT.observation_size,) and obs.dtype == np.float32
    assert info == {"event": None}
    check_env(env.unwrapped, skip_render_check=True)


def test_beams_hold_inverse_distance_in_the_slot_of_the_first_hit():
    env = CraftingEnv(LAYOUT, world_config(7, 5, trees=1))
    obs, _ = env.reset(options={"world": hand_world(7, 5, {(4, 2): "trees"}, (2, 2, 1), (1, 0, 2))})
    expected = np.zeros((8, WIDTH), dtype=np.float32)
    expected[0, 0] = 0.5  # forward (east): the tree two cells ahead
    for k in range(1, 8):  # every other beam meets the wall after two cells
        expected[k, 4] = 0.5 if k % 2 == 0 else D / 2
    np.testing.assert_allclose(_beams(obs), expected, rtol=1e-6)
    np.testing.assert_array_equal(obs[8 * WIDTH :], [1, 0, 2])


def test_paper_encoding_reads_distance_over_the_grid_diagonal():
    layout = CraftingLayout.from_classes(POGO_CLASSES, {"beam_encoding": "paper"})
    env = CraftingEnv(layout, world_config(7, 5, trees=1))
    obs, _ = env.reset(options={"world": hand_world(7, 5, {(4, 2): "trees"}, (2, 2, 1))})
    diagonal = math.hypot(7, 5)
    assert _beams(obs)[0, 0] == pytest.approx(2 / diagonal)
    assert _beams(obs)[1, 4] == pytest.approx(2 * math.sqrt(2) / diagonal)
    assert ((_beams(obs) > 0).sum(axis=1) == 1).all()


def test_beams_turn_with_the_agent():
    env = CraftingEnv(LAYOUT, world_config(7, 5, trees=1))
    env.reset(options={"world": hand_world(7, 5, {(4, 2): "trees"}, (2, 2, 1))})
    obs, *_ = env.step(LEFT)  # now facing north: the tree is on the right (beam 2)
    assert env.pose == (2, 2, 0)
    assert _beams(obs)[2, 0] == pytest.approx(0.5)
    assert _beams(obs)[0, 4] == pytest.approx(0.5) and _beams(obs)[0, 0] == 0.0


def test_forward_moves_only_into_free_cells():
    env = CraftingEnv(LAYOUT, world_config(7, 5, trees=1))
    env.reset(options={"world": hand_world(7, 5, {(4, 2): "trees"}, (2, 2, 1))})
    env.step(FORWARD)
    assert env.pose == (3, 2, 1)
    env.step(FORWARD)  # the tree blocks
    assert env.pose == (3, 2, 1)
    env.step(RIGHT)
    env.step(FORWARD)
    env.step(FORWARD)  # the wall blocks
    assert env.pose == (3, 3, 2)


def test_break_collects_and_reports_the_event():
    env = CraftingEnv(LAYOUT, world_config(7, 5, trees=1, gems=1, crafting_table=1))
    world = hand_world(7, 5, {(3, 2): "trees", (2, 1): "gems", (2, 3): "crafting_table"}, (2, 2, 1))
    env.reset(options={"world": world})
    obs, reward, terminated, truncated, info = env.step(BREAK)
    assert info["event"] == "collect trees" and reward == -1.0 and not terminated and not truncated
    assert env.inventory == (1, 0, 0) and env.grid[2, 3] == 0
    np.testing.assert_array_equal(obs[-3:], [1, 0, 0])
    assert env.step(BREAK)[4]["event"] is None  # nothing in front any more
    env.step(LEFT)
    assert env.step(BREAK)[4]["event"] == "collect gems"  # distractors are collected like any object
    env.step(LEFT)
    env.step(LEFT)
    assert env.step(BREAK)[4]["event"] is None  # the crafting table cannot be broken
    assert env.grid[3, 2] == LAYOUT.object_classes.index("crafting_table") + 1


@pytest.mark.parametrize(
    ("inventory", "crafted"), [((2, 1, 0), True), ((1, 1, 0), False), ((3, 0, 2), False)]
)
def test_craft_needs_the_recipe_and_the_station(inventory, crafted):
    env = CraftingEnv(LAYOUT, world_config(7, 5, crafting_table=1))
    env.reset(options={"world": hand_world(7, 5, {(3, 2): "crafting_table"}, (2, 2, 1), inventory)})
    info = env.step(CRAFT)[4]
    assert (info["event"] == "craft") is crafted
    used = (2, 1, 0) if crafted else (0, 0, 0)
    assert env.inventory == tuple(a - b for a, b in zip(inventory, used, strict=True))
    env.step(LEFT)
    assert env.step(CRAFT)[4]["event"] is None  # not facing the table


def test_truncation_at_max_steps():
    env = CraftingEnv(LAYOUT, TARGET, max_steps=5, seed=1)
    env.reset()
    flags = [env.step(LEFT)[3] for _ in range(5)]
    assert flags == [False, False, False, False, True]


def test_observation_layout_stays_fixed_when_a_class_is_absent():
    env = CraftingEnv(LAYOUT, world_config(8, 8, trees=2, crafting_table=1), seed=4)
    assert env.observation_space.shape == (LAYOUT.observation_size,)
    rng = np.random.default_rng(0)
    obs, _ = env.reset()
    seen = [obs]
    for a in rng.integers(5, size=300):
        seen.append(env.step(a)[0])
    beams = np.stack([_beams(o) for o in seen])
    assert (beams[:, :, 1] == 0).all() and (beams[:, :, 3] == 0).all()  # no rocks, no gems
    assert (beams[:, :, 0] > 0).any() and (beams[:, :, 2] > 0).any()  # trees and the table keep their slots


def test_invalid_action_and_world_are_rejected():
    env = CraftingEnv(LAYOUT, world_config(7, 5))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    with pytest.raises(ValueError, match="does not fit"):
        env.reset(options={"world": hand_world(6, 5, {}, (2, 2, 1))})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not in 0..4"):
        env.step(5)


def test_ansi_render_shows_walls_objects_and_agent():
    env = CraftingEnv(LAYOUT, world_config(5, 4, trees=1), render_mode="ansi")
    env.reset(options={"world": hand_world(5, 4, {(3, 1): "trees"}, (1, 2, 0))})
    assert env.render() == "#####\n#..T#\n#^..#\n#####"
