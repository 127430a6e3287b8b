"""The gymnasium form of a vectorised event env: one sub-env behind `gymnasium.Env` (one implementation).

`OneEnv` wraps a vectorised env built with one sub-env (its stream `stream` of `seed`), so the single env
reproduces sub-env `stream` of a vectorised env with the same seed step for step. `reset(seed=s)` restarts
the stream; `reset(options={"scene": s})` starts from a given initial state (the vectorised env's
`load_scene`) instead of a sampled one; the event of a step is `info["event"]` (its name, or None); `state()`
is the vectorised env's `state(0)`. Subclasses build the vectorised env and the observation space.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np


class OneEnv(gym.Env[np.ndarray, np.int64]):
    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, vec: Any, observation_space: gym.spaces.Box):
        self._vec = vec
        self.event_names: tuple[str, ...] = vec.event_names
        self.action_space = gym.spaces.Discrete(vec.num_actions)
        self.observation_space = observation_space

    @staticmethod
    def entropy(seed: int | None) -> int:
        """The run seed of the wrapped env: `seed`, or fresh entropy when None."""
        return seed if seed is not None else int(np.random.SeedSequence().entropy % (2**63))

    def _load(self, options: dict[str, Any]) -> np.ndarray | None:
        """The full observation after a reset to the state `options["scene"]`, or None to sample one."""
        scene = options.get("scene")
        return None if scene is None else self._vec.load_scene(0, scene)

    def state(self) -> Any:
        """The true state of the one sub-env (the vectorised env's `state(0)`), for tests and planners."""
        return self._vec.state(0)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self._vec.reseed(seed)
        obs = self._load(options or {})
        if obs is None:
            obs = self._vec.reset()
        return obs[0].copy(), {"event": None}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        out = self._vec.step(np.array([int(action)]))
        event = self.event_names[out.event[0]] if out.event[0] >= 0 else None
        return out.obs[0].copy(), float(out.reward[0]), False, bool(out.truncated[0]), {"event": event}

    def close(self) -> None:
        close = getattr(self._vec, "close", None)
        if close is not None:
            close()
