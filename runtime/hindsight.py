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

QRM (`runtime.baselines.qrm`) takes the same copies without the DFA part: it stores env transitions with
their letters and replays them for every DFA node, so its copy is the whole episode with the goal moved
and the relabelled letters, stored wherever a letter changed.

The DQN copies go through their own n-step windows (`runtime.nstep`), one episode at a time, into the task's
replay buffer, scaled by `reward_scale` like every stored reward. They are no interactions: budgets,
thresholds, curves, ε's decay and the update ratio count env steps only. Nothing here draws a random number,
so a run with hindsight is as deterministic per seed as one without. Action repeat is refused (a repeated
decision's achieved point would not be the env's own test with the goal moved), and so is an env without a
movable goal (`HindsightError`, E215).
"""

from __future__ import annotations

from dataclasses import dataclass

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


class Episodes:
    """Every sub-env's current episode, step by step (what a copy is made of): observations before and
    after each action, the actions, the env's own rewards, its events and its achieved goals."""

    def __init__(self, product: ProductVecEnv):
        goal = getattr(product.env, "hindsight_goal", None)
        if not isinstance(goal, HindsightGoal):
            raise HindsightError(
                "the training option hindsight needs an environment with a movable goal "
                "(agcl/PandaPickPlace-v0) and action_repeat = 1",
                hints=("remove `hindsight = true` from `training { }`, or set action_repeat = 1",),
            )
        self.goal = goal
        n, horizon, size = product.num_envs, int(product.env.max_steps), product.observation_size
        self.obs = np.zeros((n, horizon, size), dtype=np.float32)
        self.next_obs = np.zeros((n, horizon, size), dtype=np.float32)
        self.action = np.zeros((n, horizon), dtype=np.int64)
        self.reward = np.zeros((n, horizon), dtype=np.float64)
        self.event = np.zeros((n, horizon), dtype=np.int64)
        self.achieved = np.full((n, horizon, goal.stop - goal.start), np.nan)
        self.length = np.zeros(n, dtype=np.int64)

    def record(self, obs: np.ndarray, actions: np.ndarray, step: ProductStep) -> list[tuple[int, int]]:
        """One vectorised step; (sub-env, length) of each episode it ended without success (their records
        stay readable until the sub-env's next step)."""
        if step.achieved is None or step.env_reward is None:
            raise HindsightError(
                "the environment reported no achieved goals", hints=("set action_repeat = 1",)
            )
        rows, t = np.arange(len(actions)), self.length
        self.obs[rows, t], self.next_obs[rows, t] = obs, step.next_obs
        self.action[rows, t], self.reward[rows, t] = actions, step.env_reward
        self.event[rows, t], self.achieved[rows, t] = step.event, step.achieved
        self.length += 1
        ended = [(e, int(self.length[e])) for e in np.flatnonzero(step.done & ~step.success).tolist()]
        self.length[step.done] = 0
        return ended

    def relabelled(self, e: int, length: int) -> Copy | None:
        """Sub-env e's episode of `length` steps with its goal moved to the last point it achieved (its goal
        columns shifted, the goal's event where the moved goal fires and nowhere else); None when it
        achieved none."""
        achieved, events = self.achieved[e, :length], self.event[e, :length]
        hits = np.flatnonzero(~np.isnan(achieved).any(axis=1))
        if not len(hits):
            return None
        goal = self.goal
        moved = achieved[hits[-1]]
        fires = goal.fires(achieved, moved)
        obs, nxt = self.obs[e, :length].copy(), self.next_obs[e, :length].copy()
        shift = moved.astype(np.float32)
        obs[:, goal.start : goal.stop] += shift
        nxt[:, goal.start : goal.stop] += shift
        return Copy(
            obs,
            nxt,
            self.action[e, :length].copy(),
            self.reward[e, :length].copy(),
            events.copy(),
            np.where(fires, goal.event, np.where(events == goal.event, -1, events)),
        )


@dataclass(frozen=True, slots=True)
class Copy:
    """An episode with its goal moved (`Episodes.relabelled`)."""

    obs: np.ndarray  # (T, D) float32, the goal columns shifted
    next_obs: np.ndarray  # (T, D)
    action: np.ndarray  # (T,) int64
    env_reward: np.ndarray  # (T,) float64, the env's own
    events: np.ndarray  # (T,) int64: the episode's own events
    moved: np.ndarray  # (T,) int64: its events with the goal moved


class Hindsight:
    """Records every sub-env's episode and stores the relabelled copy of those that qualify into a DQN
    task's replay buffer (module docstring). `episodes` counts the copies stored."""

    def __init__(
        self, env: ProductVecEnv | ShapedProductVecEnv, gamma: float, n_step: int, reward_scale: float
    ):
        product = env.product if isinstance(env, ShapedProductVecEnv) else env
        self.recorder = Episodes(product)
        self.table = product.table
        self.initial = product.dfa.initial
        self.accepting, self.live = product.goal_nodes, product.live_nodes
        self.goal_reward = product.goal_reward
        self.one_hot = product.env.observation_size if product.observe_dfa_state else None
        self.shaping = (env.potential, env.gamma) if isinstance(env, ShapedProductVecEnv) else None
        self.reward_scale = reward_scale
        self.windows = NStepWindows(n_step, gamma)
        self.episodes = 0

    def record(self, obs: np.ndarray, actions: np.ndarray, step: ProductStep, buffer: ReplayBuffer) -> None:
        """One vectorised step of the task; the copies of the episodes it ended go into `buffer`."""
        for e, length in self.recorder.record(obs, actions, step):
            copy = self.recorder.relabelled(e, length)
            if copy is not None:
                self._store(copy, buffer)

    def _path(self, events: np.ndarray) -> np.ndarray:
        """The DFA nodes of a run over `events` (T,), from the initial node: T + 1 of them."""
        nodes = np.empty(len(events) + 1, dtype=np.int64)
        nodes[0] = self.initial
        for t, event in enumerate(events.tolist()):
            nodes[t + 1] = self.table[nodes[t], event + 1]
        return nodes

    def _store(self, copy: Copy, buffer: ReplayBuffer) -> None:
        path = self._path(copy.moved)
        if np.array_equal(path, self._path(copy.events)):
            return
        terminal = self.accepting[path[1:]] | ~self.live[path[1:]]
        end = int(np.argmax(terminal)) + 1 if terminal.any() else len(terminal)
        path, terminal = path[: end + 1], terminal[:end]
        obs, nxt = copy.obs[:end], copy.next_obs[:end]
        if self.one_hot is not None:
            obs[:, self.one_hot :] = 0.0
            nxt[:, self.one_hot :] = 0.0
            steps = np.arange(end)
            obs[steps, self.one_hot + path[:-1]] = 1.0
            nxt[steps, self.one_hot + path[1:]] = 1.0
        reward = copy.env_reward[:end] + self.goal_reward * self.accepting[path[1:]]
        if self.shaping is not None:
            potential, gamma = self.shaping
            reward = reward + shaping_terms(potential, gamma, path[:-1], path[1:], terminal)
        reward = (reward.astype(np.float32) * self.reward_scale).astype(np.float32)
        for t in range(end):
            last = np.array([t == end - 1])
            window = slice(t, t + 1)
            self.windows.add(
                buffer, obs[window], copy.action[window], reward[window], nxt[window], terminal[window], last
            )
        self.episodes += 1
