"""DQN: the Q-network, the replay buffer, the ε schedule, the hyperparameters and ONE update function.

The update (`td_update`) is the whole learning rule on one screen: Double-DQN targets from the target
network, bootstrapping masked by `terminated` only (a time-limit truncation still bootstraps), Huber loss,
gradient-norm clipping, one Adam step. Everything random is drawn from generators seeded by the caller;
`configure_torch` pins torch to one thread, as every process that trains must.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import nn


def configure_torch(seed: int) -> None:
    """One torch thread per process (small MLPs run faster so on shared cores), seeded global generator."""
    torch.set_num_threads(1)
    torch.manual_seed(seed)


@dataclass(frozen=True, slots=True)
class DQNConfig:
    """Hyperparameters; defaults tuned on the crafting gridworld (docs/runtime.md); see `from_options`."""

    hidden: tuple[int, ...] = (64, 64)
    lr: float = 1e-3
    gamma: float = 0.98
    batch_size: int = 128
    buffer_size: int = 50_000
    learning_starts: int = 1_000  # interactions per task before the first update
    interactions_per_update: int = 2  # the update ratio: one gradient step per this many env interactions
    target_update: int = 250  # gradient steps between target-network syncs
    double_dqn: bool = True
    huber_delta: float = 1.0
    max_grad_norm: float = 10.0
    eps_start: float = 1.0  # for a task learned from scratch
    eps_start_transfer: float = 0.5  # for a task that starts from transferred values
    eps_end: float = 0.05
    eps_decay: int = 20_000  # interactions over which ε decays linearly to eps_end
    num_envs: int = 16
    reward_scale: float = 0.01  # rewards are multiplied by this before learning (fixed, not z-scored)
    distill_width_factor: float = 4.0  # a combined network wider than this × base width is distilled back
    distill_steps: int = 2_000
    distill_batch: int = 256
    log_every: int = 1_024  # interactions between learning-curve points

    @classmethod
    def from_options(cls, options: Mapping[str, Any]) -> DQNConfig:
        """The defaults overridden by `plan.training.options` (unknown names are a clear error)."""
        names = {f.name: f for f in dataclasses.fields(cls)}
        unknown = sorted(set(options) - set(names))
        if unknown:
            raise ValueError(f"unknown training option(s) {unknown}; known: {sorted(names)}")
        values: dict[str, Any] = {}
        for key, value in options.items():
            default = getattr(cls(), key)
            if isinstance(default, tuple):
                parts = value.replace("x", ",").split(",") if isinstance(value, str) else value
                values[key] = tuple(int(v) for v in parts)  # "64,64", "64x64" or a list
            elif isinstance(default, bool):
                values[key] = bool(value)
            else:
                values[key] = type(default)(value)
        return cls(**values)


def mlp(inputs: int, hidden: Sequence[int], outputs: int) -> nn.Sequential:
    """Linear/ReLU layers ending in a linear layer: the Q-network shape `transfer` knows how to stack."""
    layers: list[nn.Module] = []
    width = inputs
    for h in hidden:
        layers += [nn.Linear(width, h), nn.ReLU()]
        width = h
    layers.append(nn.Linear(width, outputs))
    return nn.Sequential(*layers)


def linear_layers(net: nn.Sequential) -> list[nn.Linear]:
    return [m for m in net if isinstance(m, nn.Linear)]


def hidden_widths(net: nn.Sequential) -> tuple[int, ...]:
    return tuple(layer.out_features for layer in linear_layers(net)[:-1])


def epsilon(config: DQNConfig, interactions: int, transferred: bool) -> float:
    """Linear decay from the start value to eps_end over eps_decay interactions of the task, then constant."""
    start = config.eps_start_transfer if transferred else config.eps_start
    frac = min(1.0, interactions / max(1, config.eps_decay))
    return start + frac * (config.eps_end - start)


class ReplayBuffer:
    """A numpy ring buffer of transitions (obs, action, reward, next_obs, terminated)."""

    def __init__(self, capacity: int, obs_size: int):
        self.capacity = capacity
        self.obs = np.zeros((capacity, obs_size), np.float32)
        self.next_obs = np.zeros((capacity, obs_size), np.float32)
        self.action = np.zeros(capacity, np.int64)
        self.reward = np.zeros(capacity, np.float32)
        self.terminated = np.zeros(capacity, np.float32)
        self.size = 0
        self.pos = 0

    def add(
        self,
        obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        next_obs: np.ndarray,
        terminated: np.ndarray,
    ) -> None:
        """Adds a batch of transitions (one per sub-env), wrapping around at capacity."""
        n = len(action)
        idx = (self.pos + np.arange(n)) % self.capacity
        self.obs[idx] = obs
        self.action[idx] = action
        self.reward[idx] = reward
        self.next_obs[idx] = next_obs
        self.terminated[idx] = terminated
        self.pos = int((self.pos + n) % self.capacity)
        self.size = min(self.capacity, self.size + n)

    def sample(self, rng: np.random.Generator, batch_size: int) -> Batch:
        idx = rng.integers(0, self.size, size=batch_size)
        return Batch(
            obs=torch.from_numpy(self.obs[idx]),
            action=torch.from_numpy(self.action[idx]),
            reward=torch.from_numpy(self.reward[idx]),
            next_obs=torch.from_numpy(self.next_obs[idx]),
            terminated=torch.from_numpy(self.terminated[idx]),
        )

    def states(self) -> np.ndarray:
        """The stored observations (for distillation)."""
        return self.obs[: self.size]


@dataclass(frozen=True, slots=True)
class Batch:
    obs: torch.Tensor
    action: torch.Tensor
    reward: torch.Tensor
    next_obs: torch.Tensor
    terminated: torch.Tensor


def td_targets(
    online: nn.Module, target: nn.Module, batch: Batch, gamma: float, double: bool
) -> torch.Tensor:
    """r + γ·(1 − terminated)·Q_target(s', a*); a* = argmax of the online net (Double DQN) or the target."""
    with torch.no_grad():
        next_q = target(batch.next_obs)
        best = online(batch.next_obs).argmax(1, keepdim=True) if double else next_q.argmax(1, keepdim=True)
        bootstrap = next_q.gather(1, best).squeeze(1)
        return batch.reward + gamma * (1.0 - batch.terminated) * bootstrap


def td_loss(online: nn.Module, target: nn.Module, batch: Batch, config: DQNConfig) -> torch.Tensor:
    q = online(batch.obs).gather(1, batch.action.unsqueeze(1)).squeeze(1)
    y = td_targets(online, target, batch, config.gamma, config.double_dqn)
    return nn.functional.huber_loss(q, y, delta=config.huber_delta)


def td_update(
    online: nn.Module, target: nn.Module, optimizer: torch.optim.Optimizer, batch: Batch, config: DQNConfig
) -> float:
    """One gradient step on the Huber TD loss; returns the loss before the step."""
    loss = td_loss(online, target, batch, config)
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    nn.utils.clip_grad_norm_(online.parameters(), config.max_grad_norm, foreach=True)
    optimizer.step()
    return loss.item()


def make_optimizer(net: nn.Module, config: DQNConfig) -> torch.optim.Optimizer:
    # fused: one kernel over all parameters; about 1.2x more updates/s than foreach for these small MLPs
    return torch.optim.Adam(net.parameters(), lr=config.lr, fused=True)


def greedy_actions(net: nn.Module, obs: np.ndarray) -> np.ndarray:
    with torch.no_grad():
        return net(torch.from_numpy(obs)).argmax(1).numpy()


def epsilon_greedy(
    net: nn.Module, obs: np.ndarray, eps: float, num_actions: int, rng: np.random.Generator
) -> np.ndarray:
    """Greedy actions, each replaced by a uniform one with probability eps (one draw per sub-env)."""
    actions = greedy_actions(net, obs)
    explore = rng.random(len(actions)) < eps
    random_actions = rng.integers(0, num_actions, size=len(actions))
    return np.where(explore, random_actions, actions)


def network_state(net: nn.Sequential) -> dict[str, Any]:
    """A picklable description of a Q-network: its shape and its weights (CPU tensors)."""
    layers = linear_layers(net)
    return {
        "inputs": layers[0].in_features,
        "hidden": list(hidden_widths(net)),
        "outputs": layers[-1].out_features,
        "weights": {k: v.detach().clone() for k, v in net.state_dict().items()},
    }


def network_from_state(state: Mapping[str, Any]) -> nn.Sequential:
    net = mlp(int(state["inputs"]), [int(h) for h in state["hidden"]], int(state["outputs"]))
    net.load_state_dict(state["weights"])
    return net
