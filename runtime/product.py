"""The env × DFA product: env events → propositions → DFA step, goal reward, success and dead-end termination.

A step's letter is the set of propositions whose event the env reported in that step (∅ when none; the
environment reports at most one event per step, so the possible letters are ∅ and one letter per event). The
DFA's successor for every (node, letter) is tabulated once (`agcl_dsl.ltlf.analysis.transition_table`), so a
vectorised step is one array lookup. A task succeeds when the DFA enters a node of `accepting` (its goal: the
target's accepting nodes, or a source task's DFA node): the goal reward is added and the episode terminates.
Entering a node from which no node of `accepting` can be reached with the possible letters terminates the
episode as a failure. Reaching the env's time limit first truncates it. Finished envs are reset inside
`step`: `next_obs` is what the action led to (for the replay buffer), `obs` is what to act on next. A step is
one action per sub-env; with action repeat (`runtime.envs.repeat`) it covers up to k env steps, and
`episode_length` and `env_steps` (the step's interactions) count env steps.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from agcl_dsl.ltlf.analysis import transition_table
from agcl_dsl.ltlf.dfa import DFA
from agcl_dsl.plan import PlanProposition
from runtime.envs.errors import EnvironmentConfigError


class ProductError(EnvironmentConfigError):
    """The DFA, propositions and environment do not fit together (e.g. an event the env never reports)."""


class EventStep(Protocol):
    obs: np.ndarray
    reward: np.ndarray
    truncated: np.ndarray
    event: np.ndarray


class EventVecEnv(Protocol):
    """What the product needs of an environment (CraftingVecEnv is one)."""

    num_envs: int
    observation_size: int
    num_actions: int
    event_names: tuple[str, ...]

    def reset(self) -> np.ndarray: ...
    def reset_where(self, mask: np.ndarray) -> np.ndarray: ...
    def step(self, actions: np.ndarray) -> EventStep: ...


@dataclass(frozen=True, slots=True)
class ProductStep:
    next_obs: np.ndarray  # (N, D) float32: after the action, before any reset
    obs: np.ndarray  # (N, D) float32: next_obs with finished envs reset
    reward: np.ndarray  # (N,) float32: env reward + goal reward on success
    terminated: np.ndarray  # (N,) bool: success or dead end (no bootstrapping)
    truncated: np.ndarray  # (N,) bool: time limit, not terminated
    done: np.ndarray  # (N,) bool: terminated | truncated
    success: np.ndarray  # (N,) bool
    episode_return: np.ndarray  # (N,) float64, valid where done
    episode_length: np.ndarray  # (N,) int64 env steps, valid where done
    event: np.ndarray  # (N,) int16: the env's event this step (index into env.event_names, -1 for none)
    env_steps: int  # env steps this step took, summed over sub-envs: its interactions (num_envs, or more
    # with action repeat: `runtime.envs.repeat`)
    env_reward: np.ndarray | None = None  # (N,) float32: the env's own reward (no goal reward, no shaping)
    achieved: np.ndarray | None = None  # the env's `EnvStep.achieved` (runtime.hindsight), None: not reported


def letters_by_event(
    event_names: tuple[str, ...], propositions: tuple[PlanProposition, ...]
) -> tuple[frozenset[str], ...]:
    """Letter 0 is ∅; letter 1 + e is the set of propositions made true by event e."""
    known = set(event_names)
    for p in propositions:
        if p.event not in known:
            raise ProductError(
                f"proposition {p.name!r} needs event {p.event!r}, which the environment never reports "
                f"(its events: {', '.join(map(repr, event_names))})"
            )
    return (frozenset(),) + tuple(
        frozenset(p.name for p in propositions if p.event == name) for name in event_names
    )


def goal_distances(table: np.ndarray, goal: frozenset[int]) -> np.ndarray:
    """Fewest steps from each node to a node of `goal` over the table's letters; -1 where none is reachable.

    A node with distance -1 is a dead end; the distances are what distance-based shaping of the DFA uses.
    """
    distance = np.full(table.shape[0], -1, dtype=np.int64)
    distance[sorted(goal)] = 0
    k = 0
    while True:
        reached = (distance < 0) & (distance[table] == k).any(axis=1)
        if not reached.any():
            return distance
        k += 1
        distance[reached] = k


class ProductVecEnv:
    """A vectorised event env stepped together with the DFA, one DFA node per sub-env.

    Attributes: `num_envs`, `num_actions`, `observation_size` (env observation + one-hot DFA node when
    `observe_dfa_state`), `table` (DFA successor per node and letter: column 0 is ∅, column 1 + e the
    letter of env event e), `goal_distance` (per node, fewest letters to the goal, -1 for dead ends),
    `goal_nodes` and `live_nodes` (per node: whether it is a goal node; whether a goal node can be reached
    from it), `dfa_nodes`.
    """

    def __init__(
        self,
        env: EventVecEnv,
        dfa: DFA,
        accepting: frozenset[int],
        propositions: tuple[PlanProposition, ...],
        goal_reward: float,
        observe_dfa_state: bool,
    ):
        bad = sorted(q for q in accepting if not 0 <= q < dfa.num_states)
        if not accepting or bad:
            raise ProductError(f"goal nodes {sorted(accepting)} are not a non-empty set of DFA nodes")
        self.env = env
        self.dfa = dfa
        self.accepting = frozenset(accepting)
        self.goal_reward = float(goal_reward)
        self.observe_dfa_state = bool(observe_dfa_state)
        self.num_envs = env.num_envs
        self.num_actions = env.num_actions
        self.observation_size = env.observation_size + (dfa.num_states if observe_dfa_state else 0)
        letters = letters_by_event(env.event_names, propositions)
        self.table = np.array(transition_table(dfa, letters), dtype=np.int64).reshape(dfa.num_states, -1)
        self.goal_nodes = np.zeros(dfa.num_states, dtype=bool)  # per DFA node: one of `accepting`
        self.goal_nodes[list(self.accepting)] = True
        self.goal_distance = goal_distances(self.table, self.accepting)
        self.live_nodes = self.goal_distance >= 0  # per DFA node: a goal node is still reachable
        if not self.live_nodes[dfa.initial]:
            raise ProductError(
                f"no goal node {sorted(accepting)} can be reached from the DFA's initial node with the "
                f"environment's events {', '.join(map(repr, env.event_names))}"
            )
        self._node = np.full(self.num_envs, dfa.initial, dtype=np.int64)
        self._return = np.zeros(self.num_envs, dtype=np.float64)
        self._length = np.zeros(self.num_envs, dtype=np.int64)

    @property
    def dfa_nodes(self) -> np.ndarray:
        """The current DFA node of every env (a copy)."""
        return self._node.copy()

    def reset(self) -> np.ndarray:
        self._node[:] = self.dfa.initial
        self._return[:] = 0.0
        self._length[:] = 0
        return self._observe(self.env.reset())

    def step(self, actions: np.ndarray) -> ProductStep:
        out = self.env.step(actions)
        self._node = self.table[self._node, out.event.astype(np.int64) + 1]
        success = self.goal_nodes[self._node]
        terminated = success | ~self.live_nodes[self._node]
        truncated = np.asarray(out.truncated, dtype=bool) & ~terminated
        done = terminated | truncated
        reward = (out.reward + np.float32(self.goal_reward) * success).astype(np.float32)
        self._return += reward
        steps = getattr(out, "steps", None)  # env steps per sub-env (action repeat), else one each
        self._length += 1 if steps is None else steps
        episode_return, episode_length = self._return.copy(), self._length.copy()
        next_obs = self._observe(out.obs)
        obs = next_obs
        if done.any():
            env_obs = self.env.reset_where(done)
            self._node = np.where(done, self.dfa.initial, self._node)
            self._return[done] = 0.0
            self._length[done] = 0
            obs = self._observe(env_obs)
        return ProductStep(
            next_obs,
            obs,
            reward,
            terminated,
            truncated,
            done,
            success,
            episode_return,
            episode_length,
            out.event,
            self.num_envs if steps is None else int(steps.sum()),
            np.asarray(out.reward, dtype=np.float32),
            getattr(out, "achieved", None),
        )

    def _observe(self, env_obs: np.ndarray) -> np.ndarray:
        if not self.observe_dfa_state:
            return env_obs
        one_hot = np.zeros((self.num_envs, self.dfa.num_states), dtype=np.float32)
        one_hot[np.arange(self.num_envs), self._node] = 1.0
        return np.concatenate([env_obs, one_hot], axis=1)
