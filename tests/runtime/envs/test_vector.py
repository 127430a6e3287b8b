"""CraftingVecEnv against CraftingEnv: seeded rollouts agree env by env, resets included."""

from __future__ import annotations

import numpy as np
import pytest

from runtime.envs.crafting import CraftingEnv, CraftingLayout, CraftingVecEnv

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
