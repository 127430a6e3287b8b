"""Action repeat: each action an agent chooses is applied for up to k env steps (the setting `action_repeat`).

`RepeatVecEnv(inner, k)` wraps any vectorised event env (`runtime.envs.base.VecEnvBase`: the gridworld, both
Turtlebots, the Panda); `make_vec_env` builds it when a plan's environment settings say `action_repeat = k`
with k > 1 (k = 1, the default, builds the env itself: nothing changes).

One `step(actions)` is one agent decision per sub-env: the inner env is stepped with the same actions up to
k times, and a sub-env's repeat ends early at its first event or at its time limit (`max_steps`, counted in
env steps as always), so its decision's event is the one event its steps fired ("events OR-ed": a step
reports at most one event and the DFA reads one letter per decision, so a repeat never merges or loses an
event) and no sub-env steps past its horizon. Rewards are summed over the steps taken; the observation is
the one after the last of them. The inner env steps all sub-envs together, so a sub-env whose repeat ended
is stepped with the others and put back (the inner env's `snapshot` / `restore_where`, whose step counter is
part of the state): its state, its step counter and its observation stay as its last counted step left them.
Resets draw from the generators and steps do not, so the wrapped env is as deterministic per seed as the
inner one.

Interactions are env steps, counted honestly: the step's `steps` (per sub-env) is how many env steps each
sub-env took, and the env × DFA product's `env_steps` is their sum, which the training loops count as the
step's interactions (budgets, thresholds, curves, the update ratio and ε's decay are all in env steps), so a
run with action repeat and one without spend their budgets on the same number of env steps and their
interactions to threshold compare directly. What the agent makes is fewer decisions (about 1/k of them):
fewer stored transitions, each covering up to k env steps, with the update ratio per env step as before
(so about k gradient steps per stored transition where the default has one).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from runtime.envs.base import EnvStep

MAX_ACTION_REPEAT = 1_000


class RepeatVecEnv:
    """The inner vectorised env, each action repeated up to `repeat` env steps (module docstring)."""

    def __init__(self, inner: Any, repeat: int):
        if isinstance(repeat, bool) or not isinstance(repeat, int) or not 1 <= repeat <= MAX_ACTION_REPEAT:
            raise ValueError(f"action_repeat must be an integer in [1, {MAX_ACTION_REPEAT}], got {repeat!r}")
        self.inner = inner
        self.repeat = repeat
        self.num_envs: int = inner.num_envs
        self.num_actions: int = inner.num_actions
        self.observation_size: int = inner.observation_size
        self.event_names: tuple[str, ...] = inner.event_names
        self.max_steps: int = inner.max_steps

    def reset(self) -> np.ndarray:
        return self.inner.reset()

    def reset_where(self, mask: np.ndarray) -> np.ndarray:
        return self.inner.reset_where(mask)

    def step(self, actions: np.ndarray) -> EnvStep:
        out = self.inner.step(actions)
        obs, event, truncated = out.obs, out.event.copy(), out.truncated.copy()
        reward = out.reward.astype(np.float64)
        steps = np.ones(self.num_envs, dtype=np.int64)
        ended = (event >= 0) | truncated
        for _ in range(self.repeat - 1):
            if ended.all():
                break
            saved = self.inner.snapshot() if ended.any() else None
            nxt = self.inner.step(actions)
            if saved is not None:  # the sub-envs whose repeat ended go back to where they were
                self.inner.restore_where(ended, saved)
            going = ~ended
            reward[going] += nxt.reward[going]
            event[going] = nxt.event[going]
            truncated[going] = nxt.truncated[going]
            steps[going] += 1
            obs = np.where(going[:, None], nxt.obs, obs)
            ended = ended | (going & ((nxt.event >= 0) | nxt.truncated))
        return EnvStep(obs, reward.astype(np.float32), truncated, event, steps)

    def close(self) -> None:
        close = getattr(self.inner, "close", None)
        if close is not None:
            close()
