"""n-step transitions: each sub-env's last steps folded into the transitions a replay buffer stores.

`NStepWindows(n, gamma).add(buffer, …)` takes one vectorised step (one transition per sub-env) where the
training loop would call `ReplayBuffer.add`. With n = 1 it is that call and nothing else. With n > 1 it
keeps, per sub-env, the transitions whose n-step return is not known yet (at most n − 1 between steps) and
stores a transition once it is: (s_t, a_t, R, s_{t+k}, terminated, k) with
R = r_t + γ r_{t+1} + … + γ^{k-1} r_{t+k-1}, which the learner bootstraps as R + γ^k·(1 − terminated)·
max_a Q_target(s_{t+k}, a) (`runtime.dqn.bootstrap_discount`). k = n while the episode goes on; when it ends
inside the window every pending transition of that sub-env is stored with the steps left to the end: on
`terminated` (goal or dead end) without bootstrap, on a truncation (the time limit) bootstrapping from the
step's `next_obs`, the last state before the reset, as the one-step target does. The rewards are added in
float64, oldest first. A step's stored transitions are ordered by sub-env, each sub-env's oldest first, so
sub-envs never mix and the order is the same on every run.

The pending transitions live only inside one task's training loop: a task stops with up to n − 1 of them per
sub-env unstored, and nothing of them is checkpointed, since a run is resumed from finished tasks only
(`runtime.checkpoints`). This design (fold at add time, store complete n-step transitions) was chosen over
computing returns at sample time so that the buffer, its sampling and the learner's update see one row per
transition as before.
"""

from __future__ import annotations

import numpy as np

from runtime.dqn import ReplayBuffer


class NStepWindows:
    """Per sub-env, the last steps whose n-step return is still open (module docstring)."""

    def __init__(self, n: int, gamma: float):
        self.n, self.gamma = n, gamma
        self.powers = np.array([gamma**j for j in range(n)], dtype=np.float64)
        self._t = 0  # vectorised steps added; step t's transitions sit in slot t % n
        self._obs: np.ndarray | None = None  # (n, envs, obs)
        self._action = self._reward = self._pending = np.zeros(0)

    def add(
        self,
        buffer: ReplayBuffer,
        obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        next_obs: np.ndarray,
        terminated: np.ndarray,
        done: np.ndarray,
    ) -> None:
        """One vectorised step: sub-env e went from obs[e] by action[e] to next_obs[e] with reward[e];
        `done` (terminated or truncated) ends its episode. Stores the transitions whose return is complete."""
        n = self.n
        if n == 1:
            buffer.add(obs, action, reward, next_obs, terminated)
            return
        if self._obs is None:
            envs = len(action)
            self._obs = np.zeros((n, envs, obs.shape[1]), dtype=obs.dtype)
            self._action = np.zeros((n, envs), dtype=np.int64)
            self._reward = np.zeros((n, envs), dtype=np.float64)
            self._pending = np.zeros(envs, dtype=np.int64)
        slot = self._t % n
        self._obs[slot], self._action[slot], self._reward[slot] = obs, action, reward
        self._pending += 1
        done = np.asarray(done, dtype=bool)
        full = np.flatnonzero((self._pending == n) & ~done)  # each stores its oldest transition
        ended = np.flatnonzero(done)  # each stores all its pending transitions
        env = np.concatenate([full, np.repeat(ended, self._pending[ended])])
        # age: the steps back from this one to the transition's own (its return spans age + 1 steps)
        age = np.concatenate(
            [np.full(len(full), n - 1), *(np.arange(self._pending[e] - 1, -1, -1) for e in ended)]
        ).astype(np.int64)
        order = np.lexsort((-age, env))  # by sub-env, oldest first
        env, age = env[order], age[order]
        if len(env):
            start = (self._t - age) % n
            ret = np.zeros(len(env))
            for j in range(n):  # the j-th reward of each return, oldest first
                ret += np.where(j <= age, self.powers[j] * self._reward[(start + j) % n, env], 0.0)
            buffer.add(
                self._obs[start, env],
                self._action[start, env],
                ret,
                next_obs[env],
                np.asarray(terminated)[env],
                age + 1,
            )
        self._pending[full] -= 1
        self._pending[ended] = 0
        self._t += 1
