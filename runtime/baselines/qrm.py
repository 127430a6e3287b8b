"""QRM: Q-learning for reward machines (Toro Icarte, Klassen, Valenzano & McIlraith, ICML 2018), the target's
DFA as the reward machine, on the plan's DQN.

One Q-function per DFA node, as heads on a shared body: one `mlp` whose output layer has num_nodes ×
num_actions units (head u is units u·A … u·A + A − 1). The network sees the env observation only; the DFA
node is kept outside it and picks the head. Heads rather than separate networks: one forward pass gives every
node's values for a whole batch, so the counterfactual update of all nodes is one forward and one backward
pass, the parameter count stays that of one DQN (plus a wider output layer), and the nodes share what they
learn about the env (where trees and rocks are). The heads of the goal and dead-end nodes exist but are
never trained nor read (those nodes are terminal).

The agent acts ε-greedily with its current node's head in the target's product (`make_product_env` with
`observe_dfa_state` False: same env, DFA, goal reward, seed and sub-envs as scratch). Every env transition
(s, a, s′, letter) is stored once, with the env reward alone (the product's reward minus its goal reward);
each gradient step replays each sampled transition counterfactually for every live non-accepting node u:
u′ = δ(u, letter) from `ProductVecEnv.table`, reward r + goal_reward·[u′ accepting] (× reward_scale),
terminal when u′ is accepting or a dead end, target y = r_u + γ·(1 − terminal)·Q_target(s′, u′, a*) with
a* = argmax Q_online(s′, u′, ·) (Double DQN; the target net's own argmax with `double_dqn` false). The loss
is the mean Huber loss over all (transition, node) pairs, clipped at `max_grad_norm`, one Adam step; the
plan's lr, γ, batch, buffer, learning_starts, interactions_per_update, target_update and ε schedule, as in
`runtime.train`. The update is `runtime.dqn.TDLearner`'s fast path (flat buffers, the hand-written backward
pass, clipping, Adam) with QRM's output gradient; tests/runtime/baselines/test_qrm.py checks it against the
same loss with torch autograd + `torch.optim.Adam`.

Time-to-threshold is measured on the real episodes (from the DFA's initial node, as the product runs them):
the plan's threshold over its window of the product's success (or unshaped return). Every interaction is on
the target: source_interactions = 0.

Simplifications: the replay buffer's last column, a terminal flag for DQN, holds the transition's letter
(the terminal flag depends on the node it is replayed for); the real transitions' truncation at the time
limit bootstraps, as in DQN; nothing is written to the run's folder. The loop is `runtime.train.train_task`'s
(act, store, then the update ratio, target syncs, threshold and curve of `runtime.bookkeeping`, the same
objects) with this learner's action values and stored transition. With the option `hindsight`
(`runtime.hindsight`), each failed episode that let a cube go on the table is also stored whole with its goal
moved there and its letters relabelled, where a letter changed (`details.relabelled_episodes` counts them);
the option `n_step` is not used (the stored transitions are one-step).
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch
from torch import nn

from agcl_dsl.plan import Plan
from runtime.agent import Agent
from runtime.baselines import MethodResult, Progress
from runtime.baselines.target import target_job
from runtime.bookkeeping import LearningLog
from runtime.dqn import (
    Batch,
    DQNConfig,
    Exploration,
    TDLearner,
    configure_torch,
    mlp,
    sized_to_task,
)
from runtime.envs import episode_horizon
from runtime.executor import RunSettings
from runtime.hindsight import Episodes
from runtime.product import ProductVecEnv
from runtime.train import make_product_env


class QRMLearner(TDLearner):
    """Per-node Q heads on one MLP and the counterfactual update of all live non-accepting nodes.

    It is `TDLearner` (flat buffers, the hand-written backward pass, clipping and Adam) with QRM's loss: the
    output gradient has one entry per (transition, node) pair, at column u·A + a of the transition's row.
    """

    def __init__(self, online: nn.Sequential, env: ProductVecEnv, config: DQNConfig):
        super().__init__(online, copy.deepcopy(online), config)
        self.num_nodes, self.num_actions = env.table.shape[0], env.num_actions
        self.table = torch.from_numpy(env.table)
        goal = np.zeros(self.num_nodes, dtype=bool)
        goal[sorted(env.accepting)] = True
        self.accepting = torch.from_numpy(goal)
        self.dead = torch.from_numpy(env.goal_distance < 0)
        self.nodes = torch.from_numpy(np.flatnonzero((env.goal_distance >= 0) & ~goal))
        self.goal_bonus = env.goal_reward * config.reward_scale

    def heads(self, q: torch.Tensor) -> torch.Tensor:
        """Network outputs (batch, num_nodes · A) as (batch, num_nodes, A)."""
        return q.view(len(q), self.num_nodes, self.num_actions)

    def act_values(self, nodes: np.ndarray) -> Callable[[torch.Tensor], torch.Tensor]:
        """The values of each sub-env's own node's head, for `epsilon_greedy`."""
        index = torch.from_numpy(nodes)
        return lambda obs: self.heads(self.online(obs))[torch.arange(len(obs)), index]

    def counterfactual(self, batch: Batch) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Per (transition, live non-accepting node): the next node, the reward and the terminal flag."""
        letter = batch.terminated.long()  # the buffer's last column holds the letter
        next_node = self.table[self.nodes.unsqueeze(0), letter.unsqueeze(1)]  # (n, K)
        success = self.accepting[next_node]
        reward = batch.reward.unsqueeze(1) + self.goal_bonus * success
        return next_node, reward, success | self.dead[next_node]

    def targets(self, batch: Batch) -> torch.Tensor:
        """y per (transition, node), (n, K): r_u + γ·(1 − terminal_u)·Q_target(s′, u′, a*)."""
        return self._node_targets(batch, self.online(batch.next_obs))

    def _node_targets(self, batch: Batch, online_next: torch.Tensor) -> torch.Tensor:
        next_node, reward, terminated = self.counterfactual(batch)
        rows = torch.arange(len(batch.action)).unsqueeze(1)
        next_q = self.heads(self.target(batch.next_obs))[rows, next_node]  # (n, K, A)
        chooser = self.heads(online_next)[rows, next_node] if self.config.double_dqn else next_q
        bootstrap = next_q.gather(2, chooser.argmax(2, keepdim=True)).squeeze(2)
        return reward + self.config.gamma * (~terminated) * bootstrap

    def update(self, batch: Batch) -> None:
        """One Adam step on the mean Huber TD loss over all (transition, live node) pairs, clipped."""
        config, n, k = self.config, len(batch.action), len(self.nodes)
        acts = self.online.activations(batch.states)  # rows :n are s, rows n: are s′
        q = acts[-1]
        y = self._node_targets(batch, q[n:])
        columns = self.nodes.unsqueeze(0) * self.num_actions + batch.action.unsqueeze(1)  # (n, K), distinct
        # d(mean Huber)/dq(s, u, a) = clamp(q − y, ±δ) / (n·K); zero elsewhere and for the s′ rows
        dq = q[:n].gather(1, columns).sub_(y).clamp_(-config.huber_delta, config.huber_delta).div_(n * k)
        self.apply_output_gradient(acts, torch.zeros(n, q.shape[1]).scatter_(1, columns, dq))


def run(
    plan: Plan, out_dir: Path, settings: RunSettings, config: DQNConfig, progress: Progress | None = None
) -> MethodResult:
    """QRM on the plan's target (see the module docstring); deterministic in settings.seed."""
    job = target_job(plan, settings, config)
    spec, threshold = job.spec, job.threshold
    config = sized_to_task(config, episode_horizon(spec.env_id, dict(spec.settings)))  # eps_decay_horizons
    configure_torch(job.seed)
    rng = np.random.default_rng(job.seed)
    env = make_product_env(dataclasses.replace(spec, observe_dfa_state=False), config.num_envs, job.seed)
    assert isinstance(env, ProductVecEnv)  # the spec has no shaping
    online = mlp(env.observation_size, config.hidden, env.table.shape[0] * env.num_actions)
    learner = QRMLearner(online, env, config)
    agent = Agent(online, learner, num_actions=env.num_actions)
    buffer, schedule = agent.buffer, agent.schedule
    log = LearningLog(threshold, config.log_every, job.budget, spec.vertex_id, progress)
    episodes, relabelled = (Episodes(env) if config.hindsight else None), 0
    explore = Exploration(config, env.table.shape[0], False)
    interactions = 0
    obs = env.reset()
    while interactions < job.budget and not log.reached:
        nodes = env.dfa_nodes
        eps = explore.epsilon(interactions, nodes)
        actions = agent.act(obs, eps, rng, learner.act_values(nodes))
        step = env.step(actions)
        explore.count(nodes, step.env_steps)
        env_reward = step.reward - np.float32(env.goal_reward) * step.success
        letter = step.event.astype(np.int64) + 1
        buffer.add(obs, actions, env_reward * config.reward_scale, step.next_obs, letter)
        for e, length in [] if episodes is None else episodes.record(obs, actions, step):
            copy = episodes.relabelled(e, length)
            if copy is not None and not np.array_equal(copy.moved, copy.events):
                buffer.add(
                    copy.obs,
                    copy.action,
                    copy.env_reward * config.reward_scale,
                    copy.next_obs,
                    copy.moved + 1,
                )
                relabelled += 1
        interactions += step.env_steps  # env steps (more than num_envs with action repeat)
        log.record(step, interactions)
        obs = step.obs
        schedule.run(interactions, rng)
        log.point(interactions, float(np.mean(eps)))
    details = {
        "episodes": log.episodes,
        "updates": schedule.updates,
        "final_return": log.mean_return,
        "replayed_nodes": [int(u) for u in learner.nodes],
        "relabelled_episodes": relabelled,
    }
    curve = ((p.interactions, p.success) for p in log.curve)
    return MethodResult.of(
        "qrm", settings, log.reached_at, interactions, 0, interactions, log.success, curve, details
    )
