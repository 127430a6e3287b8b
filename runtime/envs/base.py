"""`VecEnvBase`: what every vectorised event env shares (the gridworld, both Turtlebots, the Panda), once.

The constructor (`(layout, config, num_envs, seed, max_steps, step_reward, first_stream)`: the task's spec is
`spec_class.from_config(layout, config)`, `max_steps` and `step_reward` default to the class's `catalogue`
entry's, `agcl_dsl.environments`), the
settings and the per-sub-env generators (sub-env i draws from stream `first_stream + i` of `seed`), the
step counter and the "reset at least once" flag, the full observation array (a fresh array after every
reset, restore and step, never modified afterwards), `reset` / `reset_where`, `snapshot` /
`restore_where` (`runtime.envs.snapshot`: the snapshot's fields are the env's `_<field>` arrays) and the
end of a step (count it, observe every sub-env, the `EnvStep` with the constant step reward and the
truncation at `max_steps`). A subclass supplies its world through the hooks:

- `_allocate()`: its own state arrays, once the shared ones exist;
- `_sample(rng)`: a sub-env's initial state drawn from its generator; `_put(i, state)` puts sub-env i in it
  (and sets `_t[i] = 0`, `_started[i] = True`);
- `_observe(idx)`: the observation rows of the sub-envs `idx`;
- `_restored(idx, snapshot)` (optional): after the arrays of `idx` were put back from a snapshot.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Generic, TypeVar

import numpy as np

from agcl_dsl.environments import EnvironmentEntry
from runtime.envs.batch import checked_mask, checked_num_envs
from runtime.envs.snapshot import restore_arrays, take_snapshot
from runtime.envs.world import episode_rng

S = TypeVar("S")  # the env's snapshot dataclass


@dataclass(frozen=True, slots=True)
class EnvStep:
    obs: np.ndarray  # (N, D) float32
    reward: np.ndarray  # (N,) float32
    truncated: np.ndarray  # (N,) bool: the episode hit max_steps
    event: np.ndarray  # (N,) int16: index into event_names, -1 for none
    steps: np.ndarray | None = None  # (N,) int64 env steps each sub-env took (action repeat); None: one each
    # (N, G) float: per sub-env, the goal this step achieved, relative to the episode's goal (NaN rows: none);
    # only an env with a `hindsight_goal` (runtime.hindsight) reports it
    achieved: np.ndarray | None = None


class VecEnvBase(ABC, Generic[S]):
    """The shared state and bookkeeping of a vectorised env (module docstring)."""

    num_actions: ClassVar[int]
    catalogue: ClassVar[EnvironmentEntry]  # its defaults: max_steps, step_reward
    spec_class: ClassVar[Any]  # its `from_config(layout, config)` is the task's spec
    snapshot_class: ClassVar[type]  # the dataclass `snapshot` returns
    snapshot_extra: ClassVar[
        tuple[str, ...]
    ] = ()  # its fields that are no `_<field>` array (`snapshot` fills them)

    def __init__(
        self,
        layout: Any,
        config: Mapping[str, float],
        num_envs: int,
        seed: int,
        max_steps: int | None = None,  # None: the catalogue's default
        step_reward: float | None = None,  # None: the catalogue's default
        first_stream: int = 0,
    ):
        self.num_envs = n = checked_num_envs(num_envs)
        self.layout = layout
        self.spec = self.spec_class.from_config(layout, config)
        self.max_steps = int(self.catalogue.max_steps if max_steps is None else max_steps)
        self.step_reward = float(self.catalogue.step_reward if step_reward is None else step_reward)
        self.observation_size = layout.observation_size
        self.first_stream = int(first_stream)
        self.reseed(seed)
        self._t = np.zeros(n, dtype=np.int64)  # steps since the sub-env's last reset
        self._started = np.zeros(n, dtype=bool)  # every sub-env must be reset once before it steps
        self._all = np.arange(n, dtype=np.int64)
        self._obs = np.zeros((n, self.observation_size), dtype=np.float32)
        self._reward = np.full(n, self.step_reward, dtype=np.float32)
        self._allocate()

    def reseed(self, seed: int) -> None:
        """Restart every sub-env's generator: sub-env i draws from stream first_stream + i of `seed`."""
        self._rngs = [episode_rng(seed, self.first_stream + i) for i in range(self.num_envs)]

    def reset(self) -> np.ndarray:
        return self.reset_where(np.ones(self.num_envs, dtype=bool))

    def reset_where(self, mask: np.ndarray) -> np.ndarray:
        """Draws a new initial state for the masked sub-envs; the full observation."""
        idx = checked_mask(mask, self.num_envs)
        for i in idx.tolist():
            self._put(i, self._sample(self._rngs[i]))
        return self._refresh(idx)

    def snapshot(self) -> S:
        """A copy of every sub-env's state, for `restore_where`."""
        return take_snapshot(self, self.snapshot_class)

    def restore_where(self, mask: np.ndarray, snapshot: S) -> np.ndarray:
        """Puts the masked sub-envs back in their state of `snapshot` (taken from this env); the full obs."""
        idx = restore_arrays(self, mask, snapshot, skip=self.snapshot_extra)
        self._restored(idx, snapshot)
        return self._refresh(idx)

    def _refresh(self, idx: np.ndarray) -> np.ndarray:
        """A new full observation array with the rows `idx` observed afresh."""
        obs = self._obs.copy()
        if len(idx):
            obs[idx] = self._observe(idx)
        self._obs = obs
        return obs

    def _stepped(self, event: np.ndarray, achieved: np.ndarray | None = None) -> EnvStep:
        """The end of a step whose dynamics are done: count it, observe every sub-env."""
        self._t += 1
        self._obs = self._observe(self._all)
        return EnvStep(self._obs, self._reward.copy(), self._t >= self.max_steps, event, None, achieved)

    # Hooks (see the module docstring).
    @abstractmethod
    def _allocate(self) -> None: ...

    @abstractmethod
    def _sample(self, rng: np.random.Generator) -> Any: ...

    @abstractmethod
    def _put(self, i: int, state: Any) -> None: ...

    @abstractmethod
    def _observe(self, idx: np.ndarray) -> np.ndarray: ...

    def _restored(self, idx: np.ndarray, snapshot: S) -> None:
        """Subclasses holding more than the arrays (a physics world) update it here."""
