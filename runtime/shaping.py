"""Potential-based reward shaping on the DFA (Ng, Harada & Russell 1999), as GSRS uses it (Camacho et al.).

The potential of a DFA node ω is φ(ω) = −scale · d(ω) / d_max, with d(ω) the fewest letters from ω to the
task's goal (`ProductVecEnv.goal_distance`) and d_max the largest finite one: φ runs from −scale at the
farthest live node to 0 at the goal. A dead end (no goal reachable) counts as one letter farther than the
farthest live node, φ = −scale · (d_max + 1) / d_max, the most negative potential; it never enters a shaping
term in the product, since entering a dead end terminates the episode. The shaping term of a transition is
F = γ·φ(ω′) − φ(ω), with φ(ω′) taken as 0 when the transition terminates (goal or dead end): the potential of
the episodic setting's absorbing state is 0, which is what makes the shaping optimality-preserving (Ng et al.,
Thm. 1): along any episode Σ_t γ^t F_t telescopes to γ^T φ(ω_T) − φ(ω_0), the same for every policy up to the
last node's potential. Where the node does not change F = (γ − 1)·φ(ω), zero only at the goal or with γ = 1.

`ShapedProductVecEnv` wraps a `ProductVecEnv` and adds F to `reward` only: success, termination and the
episode returns stay those of the unshaped task, so thresholds and reported returns are unchanged. F is in the
product's reward units (scale = the goal reward by default), so the learner's `reward_scale` scales it with
the env and goal rewards: it acts on the reward the learner sees at the same scale as the goal reward.

A plan's `training.shaping = "dfa_distance"` (`plan_shaping`) shapes every task of the curriculum, sources
and target, each with the potential of its *own* goal: the spec's product measures the distance to that
task's accepting nodes (a source's DFA node, the target's accepting set), so φ_v is the task's own. With
transfer (Σβ·Q, runtime/transfer.py) the rule is: each task learns with its own potential, and the Q it
inherits is used as it is — not corrected by the sources' potentials. Shaping with φ is equivalent to
learning unshaped from an initial Q raised by φ (Wiewiora 2003), and a shaped learner's Q* is the unshaped
Q* − φ; so a successor initialised with Σβ (Q*_src − φ_src) and shaped by φ_dst behaves as an unshaped
learner initialised with Σβ Q*_src + φ_dst − Σβ φ_src: the unshaped transfer up to a bounded, node-only
offset (|φ| ≤ scale). The initialisation never changes the fixed point, so the shaped successor still
converges to its own task's optimal policy; success, termination, the threshold and every reported return
stay the unshaped task's (the wrapper shapes `reward` only).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from agcl_dsl.plan import Plan
from runtime.product import ProductStep, ProductVecEnv


@dataclass(frozen=True, slots=True)
class DistanceShaping:
    """Shaping from the DFA distance to the goal; `gamma` must be the learner's discount."""

    gamma: float
    scale: float | None = None  # |φ| of the farthest live node; None: the product's goal reward

    def wrap(self, env: ProductVecEnv) -> ShapedProductVecEnv:
        scale = env.goal_reward if self.scale is None else float(self.scale)
        return ShapedProductVecEnv(env, distance_potential(env.goal_distance, scale), self.gamma)


def plan_shaping(plan: Plan, gamma: float) -> DistanceShaping | None:
    """The shaping every task of `plan` learns with (`training.shaping`), None when it is "none"."""
    return DistanceShaping(gamma) if plan.training.shaping == "dfa_distance" else None


def distance_potential(goal_distance: np.ndarray, scale: float) -> np.ndarray:
    """φ per DFA node (see the module docstring); `goal_distance` is −1 for dead ends."""
    d_max = max(1, int(goal_distance.max()))
    distance = np.where(goal_distance >= 0, goal_distance, d_max + 1)
    return (-scale * distance / d_max).astype(np.float64)


def shaping_terms(
    potential: np.ndarray, gamma: float, node: np.ndarray, next_node: np.ndarray, terminated: np.ndarray
) -> np.ndarray:
    """F = γ·φ(ω′) − φ(ω) per transition, with φ(ω′) = 0 where the transition terminates."""
    next_potential = np.where(terminated, 0.0, potential[next_node])
    return gamma * next_potential - potential[node]


class ShapedProductVecEnv:
    """A `ProductVecEnv` whose `reward` carries the shaping term F; everything else is the product's."""

    def __init__(self, env: ProductVecEnv, potential: np.ndarray, gamma: float):
        self.product = env
        self.potential = potential
        self.gamma = float(gamma)
        self.num_envs = env.num_envs
        self.num_actions = env.num_actions
        self.observation_size = env.observation_size
        self.table = env.table
        self.goal_distance = env.goal_distance

    @property
    def dfa_nodes(self) -> np.ndarray:
        return self.product.dfa_nodes

    def reset(self) -> np.ndarray:
        return self.product.reset()

    def step(self, actions: np.ndarray) -> ProductStep:
        node = self.product.dfa_nodes
        step = self.product.step(actions)
        next_node = self.table[node, step.event.astype(np.int64) + 1]  # before the reset of finished envs
        shaping = shaping_terms(self.potential, self.gamma, node, next_node, step.terminated)
        return dataclasses.replace(step, reward=(step.reward + shaping).astype(np.float32))
