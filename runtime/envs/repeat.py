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

`RepeatAction(env, k)` is the same rule for one gymnasium env (what `gym.make` builds when the task says
`action_repeat = k`): a `step` applies the action up to k times, ends early at the first event
(`info["event"]` not None), termination or truncation, sums the rewards (in float64, then float32, as the
vectorised form does) and puts the env steps taken in `info["steps"]`; sub-env i of a `RepeatVecEnv` seeded
with s is reproduced step for step by the single env of stream i and seed s under `RepeatAction`.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from runtime.envs.base import EnvStep

MAX_ACTION_REPEAT = 1_000


def checked_repeat(repeat: Any) -> int:
    """`repeat` when it is a whole number in [1, MAX_ACTION_REPEAT]; ValueError otherwise."""
    if isinstance(repeat, bool) or not isinstance(repeat, int) or not 1 <= repeat <= MAX_ACTION_REPEAT:
        raise ValueError(f"action_repeat must be an integer in [1, {MAX_ACTION_REPEAT}], got {repeat!r}")
    return repeat


class RepeatVecEnv:
    """The inner vectorised env, each action repeated up to `repeat` env steps (module docstring)."""

    def __init__(self, inner: Any, repeat: int):
        self.inner = inner
        self.repeat = checked_repeat(repeat)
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


class RepeatAction(gym.Wrapper):
    """One gymnasium env, each action applied for up to `repeat` env steps (module docstring)."""

    def __init__(self, env: gym.Env, repeat: int):
        super().__init__(env)
        self.repeat = checked_repeat(repeat)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        total, taken = 0.0, 0
        while True:
            obs, reward, terminated, truncated, info = self.env.step(action)
            total, taken = total + float(reward), taken + 1
            if terminated or truncated or info.get("event") is not None or taken == self.repeat:
                return obs, float(np.float32(total)), terminated, truncated, {**info, "steps": taken}
