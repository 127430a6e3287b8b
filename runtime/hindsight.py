"""Hindsight goal relabelling, HER's "final" strategy (Andrychowicz et al. 2017): the DQN option `hindsight`.

For an env with a movable goal (`runtime.envs.goals.HindsightGoal`: the Panda's place goal), every episode
that ends without success and achieved a goal point on its way (a cube let go on the table) is stored a
second time, as the episode it would have been had its goal been the *last* point it achieved:
- every observation's goal columns shifted by that point (the goal minus the gripper, the goal moved);
- the goal's event at every step whose achieved point lies within the goal's tolerance of it, and at no
  other step (the env's own test with the goal moved: tests/runtime/test_hindsight.py replays the actions
  in the env with its goal moved there and compares);
- the DFA run again over the relabelled events from its initial node, its one-hot in the observations
  (when the plan observes it) rewritten, the goal reward added where the relabelled run enters a goal node,
  a dead end terminating it, the episode cut at its first terminal step; with `training.shaping` the
  shaping term recomputed with the task's potential (`runtime.shaping.shaping_terms`).
The copy is stored only where its DFA path differs from the episode's own: otherwise it would repeat the
episode's transitions with nothing learned from the move. A task whose DFA never reads the goal's event
(reach and pick only) therefore stores no copy.

The copies go through their own n-step windows (`runtime.nstep`), one episode at a time, into the task's
replay buffer, scaled by `reward_scale` like every stored reward. They are no interactions: budgets,
thresholds, curves, ε's decay and the update ratio count env steps only. Nothing here draws a random number,
so a run with hindsight is as deterministic per seed as one without. Action repeat is refused (a repeated
decision's achieved point would not be the env's own test with the goal moved), and so is an env without a
movable goal (`HindsightError`, E215).
"""

from __future__ import annotations

import numpy as np

from agcl_dsl.diagnostics import UserError
from runtime.dqn import ReplayBuffer
from runtime.envs.goals import HindsightGoal
from runtime.nstep import NStepWindows
from runtime.product import ProductStep, ProductVecEnv
from runtime.shaping import ShapedProductVecEnv, shaping_terms


class HindsightError(UserError, ValueError):
    """The option `hindsight` on a task whose env has no movable goal, or with action repeat."""

    default_code = "E215"
    default_path = "$.training.options.hindsight"


class Hindsight:
    """Records every sub-env's episode and stores the relabelled copy of those that qualify (module
    docstring). `episodes` counts the copies stored."""

    def __init__(
        self, env: ProductVecEnv | ShapedProductVecEnv, gamma: float, n_step: int, reward_scale: float
    ):
        product = env.product if isinstance(env, ShapedProductVecEnv) else env
        goal = getattr(product.env, "hindsight_goal", None)
        if not isinstance(goal, HindsightGoal):
            raise HindsightError(
                "the training option hindsight needs an environment with a movable goal "
                "(agcl/PandaPickPlace-v0) and action_repeat = 1",
                hints=("remove `hindsight = true` from `training { }`, or set action_repeat = 1",),
            )
        self.goal = goal
        self.table = product.table
        self.initial = product.dfa.initial
        self.accepting = np.zeros(len(self.table), dtype=bool)
        self.accepting[list(product.accepting)] = True
        self.live = product.goal_distance >= 0
        self.goal_reward = product.goal_reward
        self.one_hot = product.env.observation_size if product.observe_dfa_state else None
        self.shaping = (env.potential, env.gamma) if isinstance(env, ShapedProductVecEnv) else None
        self.reward_scale = reward_scale
        self.windows = NStepWindows(n_step, gamma)
        self.episodes = 0
        n, horizon, size = product.num_envs, int(product.env.max_steps), product.observation_size
        self._obs = np.zeros((n, horizon, size), dtype=np.float32)
        self._next = np.zeros((n, horizon, size), dtype=np.float32)
        self._action = np.zeros((n, horizon), dtype=np.int64)
        self._reward = np.zeros((n, horizon), dtype=np.float64)
        self._event = np.zeros((n, horizon), dtype=np.int64)
        self._achieved = np.full((n, horizon, goal.stop - goal.start), np.nan)
        self._length = np.zeros(n, dtype=np.int64)

    def record(self, obs: np.ndarray, actions: np.ndarray, step: ProductStep, buffer: ReplayBuffer) -> None:
        """One vectorised step of the task; the copies of the episodes it ended go into `buffer`."""
        if step.achieved is None or step.env_reward is None:
            raise HindsightError(
                "the environment reported no achieved goals", hints=("set action_repeat = 1",)
            )
        rows, t = np.arange(len(actions)), self._length
        self._obs[rows, t], self._next[rows, t] = obs, step.next_obs
        self._action[rows, t], self._reward[rows, t] = actions, step.env_reward
        self._event[rows, t], self._achieved[rows, t] = step.event, step.achieved
        self._length += 1
        for e in np.flatnonzero(step.done).tolist():
            if not step.success[e]:
                self._relabel(e, int(self._length[e]), buffer)
            self._length[e] = 0

    def _path(self, events: np.ndarray) -> np.ndarray:
        """The DFA nodes of a run over `events` (T,), from the initial node: T + 1 of them."""
        nodes = np.empty(len(events) + 1, dtype=np.int64)
        nodes[0] = self.initial
        for t, event in enumerate(events.tolist()):
            nodes[t + 1] = self.table[nodes[t], event + 1]
        return nodes

    def _relabel(self, e: int, length: int, buffer: ReplayBuffer) -> None:
        achieved, events = self._achieved[e, :length], self._event[e, :length]
        hits = np.flatnonzero(~np.isnan(achieved).any(axis=1))
        if not len(hits):
            return
        goal = achieved[hits[-1]]
        fires = self.goal.fires(achieved, goal)
        moved = np.where(fires, self.goal.event, np.where(events == self.goal.event, -1, events))
        path = self._path(moved)
        if np.array_equal(path, self._path(events)):
            return
        terminal = self.accepting[path[1:]] | ~self.live[path[1:]]
        end = int(np.argmax(terminal)) + 1 if terminal.any() else length
        path, terminal = path[: end + 1], terminal[:end]
        obs, nxt = self._obs[e, :end].copy(), self._next[e, :end].copy()
        shift = goal.astype(np.float32)
        obs[:, self.goal.start : self.goal.stop] += shift
        nxt[:, self.goal.start : self.goal.stop] += shift
        if self.one_hot is not None:
            obs[:, self.one_hot :] = 0.0
            nxt[:, self.one_hot :] = 0.0
            steps = np.arange(end)
            obs[steps, self.one_hot + path[:-1]] = 1.0
            nxt[steps, self.one_hot + path[1:]] = 1.0
        reward = self._reward[e, :end] + self.goal_reward * self.accepting[path[1:]]
        if self.shaping is not None:
            potential, gamma = self.shaping
            reward = reward + shaping_terms(potential, gamma, path[:-1], path[1:], terminal)
        reward = (reward.astype(np.float32) * self.reward_scale).astype(np.float32)
        action = self._action[e, :end]
        for t in range(end):
            last = np.array([t == end - 1])
            window = slice(t, t + 1)
            self.windows.add(
                buffer, obs[window], action[window], reward[window], nxt[window], terminal[window], last
            )
        self.episodes += 1
