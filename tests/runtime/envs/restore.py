"""Shared check of the vectorised envs' `snapshot` / `restore_where` (4 sub-envs): a restore gives back the
snapshot's observation, and stepping on gives exactly the future the snapshot had."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

RESET = np.array([True, False, True, False])  # sub-envs given new states between the snapshot and the restore
RESTORED = np.array([True, True, False, True])  # the sub-envs restored first


def rollout(env: Any, actions: Iterable[np.ndarray]) -> list[tuple[np.ndarray, ...]]:
    """What each step of `actions` gave: observation, reward, truncation, event."""
    return [(out.obs.copy(), out.reward, out.truncated, out.event) for out in (env.step(a) for a in actions)]


def acted(env: Any, act: Callable[[], np.ndarray], n: int) -> tuple[list[np.ndarray], list[tuple]]:
    """n steps, each by `act()` on the live state: the actions taken and what each step gave."""
    actions: list[np.ndarray] = []
    steps: list[tuple] = []
    for _ in range(n):
        actions.append(act())
        steps += rollout(env, actions[-1:])
    return actions, steps


def check_restore(env: Any, snap: Any, obs: np.ndarray, actions: list, first: list, idle: int) -> None:
    """`snap` was taken where the observation was `obs`, and `actions` then gave `first` (with an event and
    a truncation among them). New states in some sub-envs and one step of action `idle`, a restore of
    `RESTORED` (those rows are `obs` again, the others untouched), then of the rest: `actions` give `first`
    again, to the bit."""
    env.reset_where(RESET)
    before = env.step(np.full(4, idle)).obs
    restored = env.restore_where(RESTORED, snap)
    np.testing.assert_array_equal(restored[RESTORED], obs[RESTORED])
    np.testing.assert_array_equal(restored[~RESTORED], before[~RESTORED])
    env.restore_where(~RESTORED, snap)
    second = rollout(env, actions)
    assert any((event >= 0).any() for *_, event in first)  # the futures compared include events
    assert any(truncated.any() for _, _, truncated, _ in first)
    for t, (a, b) in enumerate(zip(first, second, strict=True)):
        for x, y in zip(a, b, strict=True):
            np.testing.assert_array_equal(x, y, err_msg=f"step {t}")
