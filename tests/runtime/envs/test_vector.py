"""CraftingVecEnv against CraftingEnv: seeded rollouts agree env by env, resets included."""

from __future__ import annotations

import numpy as np
import pytest

from runtime.envs.crafting import CraftingEnv, CraftingLayout, CraftingVecEnv
from runtime.envs.world import FORWARD

from .restore import check_restore, rollout
from .worlds import LAYOUT, POGO_CLASSES, TARGET, world_config

CONFIGS = {
    "target 12x12": TARGET,
    "small 6x6, relaxed placement": world_config(6, 6, trees=4, rocks=2, crafting_table=1, gems=2),
    "8x10 with a full inventory": world_config(
        8, 10, trees=2, rocks=1, crafting_table=1, trees_inv=2, rocks_inv=1
    ),
}


@pytest.mark.parametrize("seed", [0, 5, 123])
@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_vectorised_rollouts_equal_single_env_rollouts(name, seed):
    config, num_envs, steps = CONFIGS[name], 3, 250
    vec = CraftingVecEnv(LAYOUT, config, num_envs, seed, max_steps=40)
    singles = [CraftingEnv(LAYOUT, config, max_steps=40, seed=seed, stream=i) for i in range(num_envs)]
    obs = vec.reset()
    for i, env in enumerate(singles):
        np.testing.assert_array_equal(obs[i], env.reset()[0])
    rng = np.random.default_rng(seed)
    events = 0
    for t in range(steps):
        actions = rng.choice(5, size=num_envs, p=[0.3, 0.15, 0.15, 0.25, 0.15])
        out = vec.step(actions)
        for i, env in enumerate(singles):
            o, r, terminated, truncated, info = env.step(actions[i])
            np.testing.assert_array_equal(out.obs[i], o, err_msg=f"env {i}, step {t}")
            assert out.reward[i] == r and out.truncated[i] == truncated and not terminated
            assert info["event"] == (vec.event_names[out.event[i]] if out.event[i] >= 0 else None)
        events += int((out.event >= 0).sum())
        extra = rng.random(num_envs) < 0.01  # partial resets at arbitrary times, besides the time limit
        mask = out.truncated | extra
        if mask.any():
            obs = vec.reset_where(mask)
            for i in np.flatnonzero(mask):
                np.testing.assert_array_equal(obs[i], singles[i].reset()[0])
            np.testing.assert_array_equal(obs[~mask], out.obs[~mask])
    assert events > 0  # the rollouts exercised break (and, with a full inventory, craft)


def test_paper_encoding_agrees_too():
    layout = CraftingLayout.from_classes(POGO_CLASSES, {"beam_encoding": "paper"})
    vec = CraftingVecEnv(layout, TARGET, 2, seed=8)
    single = CraftingEnv(layout, TARGET, seed=8, stream=1)
    np.testing.assert_array_equal(vec.reset()[1], single.reset()[0])
    for a in np.random.default_rng(8).integers(5, size=100):
        np.testing.assert_array_equal(vec.step(np.array([0, a])).obs[1], single.step(a)[0])


def test_crafts_happen_in_the_vectorised_env():
    config = CONFIGS["8x10 with a full inventory"]
    vec = CraftingVecEnv(LAYOUT, config, 64, seed=2, max_steps=150)
    vec.reset()
    rng = np.random.default_rng(2)
    crafted = 0
    for _ in range(150):
        out = vec.step(rng.integers(5, size=64))
        crafted += int((out.event == LAYOUT.event_names.index("craft")).sum())
    assert crafted > 0


def test_returned_arrays_are_not_modified_by_later_calls():
    vec = CraftingVecEnv(LAYOUT, TARGET, 4, seed=0)
    first = vec.reset()
    kept = first.copy()
    out = vec.step(np.zeros(4, dtype=np.int64))
    after_step = out.obs.copy()
    vec.reset_where(np.array([True, False, True, False]))
    vec.step(np.full(4, 3))
    np.testing.assert_array_equal(first, kept)
    np.testing.assert_array_equal(out.obs, after_step)


def test_truncation_and_bad_inputs():
    vec = CraftingVecEnv(LAYOUT, TARGET, 2, seed=0, max_steps=3)
    with pytest.raises(RuntimeError, match="reset"):
        vec.step(np.array([1, 2]))
    vec.reset()
    flags = [vec.step(np.array([1, 2])).truncated.tolist() for _ in range(3)]
    assert flags == [[False, False], [False, False], [True, True]]
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros(3, dtype=np.int64))
    with pytest.raises(ValueError, match="0..4"):
        vec.step(np.array([0, 7]))
    with pytest.raises(ValueError, match="mask"):
        vec.reset_where(np.ones(5, dtype=bool))


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_restore_gives_the_snapshot_observation_and_the_same_future(name):
    vec = CraftingVecEnv(LAYOUT, CONFIGS[name], 4, seed=3, max_steps=30)
    rng = np.random.default_rng(3)
    vec.reset()
    for a in rng.integers(5, size=(7, 4)):  # mid-episode, so the step counter is part of the state
        obs = vec.step(a).obs
    snap = vec.snapshot()
    actions = rng.choice(5, size=(60, 4), p=[0.3, 0.15, 0.15, 0.25, 0.15])
    first = rollout(vec, actions)  # runs past max_steps: truncation comes at the same step after a restore
    check_restore(vec, snap, obs, actions, first, FORWARD)


def test_snapshot_is_a_copy_and_its_world_is_the_single_envs_start():
    vec = CraftingVecEnv(LAYOUT, TARGET, 2, seed=4)
    obs = vec.reset()
    snap = vec.snapshot()
    grid = snap.grid.copy()
    for _ in range(20):
        vec.step(np.full(2, 3))  # break whatever is ahead, turning nothing
        vec.step(np.array([0, 1]))
    np.testing.assert_array_equal(snap.grid, grid)
    single = CraftingEnv(LAYOUT, TARGET, seed=99)
    np.testing.assert_array_equal(single.reset(options={"world": snap.world(1)})[0], obs[1])


def test_restore_refuses_a_foreign_or_empty_snapshot():
    vec = CraftingVecEnv(LAYOUT, TARGET, 2, seed=0)
    unstarted = vec.snapshot()
    vec.reset()
    with pytest.raises(ValueError, match="before these sub-envs were reset"):
        vec.restore_where(np.array([False, True]), unstarted)
    other = CraftingVecEnv(LAYOUT, world_config(8, 8, trees=1), 2, seed=0)
    other.reset()
    with pytest.raises(ValueError, match="does not fit"):
        vec.restore_where(np.ones(2, dtype=bool), other.snapshot())
    with pytest.raises(ValueError, match="mask"):
        vec.restore_where(np.ones(3, dtype=bool), vec.snapshot())
