"""`Agent`: one DQN learner as a training loop holds it, built once for every loop of the runtime.

`runtime.train.train_task`, QRM, asymmetric self-play (Alice and Bob) and Teacher–Student's student each
hold a Q-network, its learner (`runtime.dqn.TDLearner`, or a subclass with its own loss), a replay buffer
for the network's inputs and the update ratio on the loop's clock (`runtime.bookkeeping.UpdateSchedule`),
and act ε-greedily by the online network (`runtime.dqn.epsilon_greedy`). `store` puts a vectorised step into
the buffer through the agent's n-step windows (`runtime.nstep`; one-step transitions with the default
`n_step` = 1): the option sizes the buffer's rows and the windows in this one place. Building them allocates
and copies only (no random draw), so it leaves every seeded stream where it was.
"""

from __future__ import annotations

import copy
from collections.abc import Callable

import numpy as np
import torch
from torch import nn

from runtime.bookkeeping import UpdateSchedule
from runtime.dqn import DQNConfig, ReplayBuffer, TDLearner, epsilon_greedy, linear_layers
from runtime.nstep import NStepWindows


class Agent:
    """A Q-network `net` and its learner, a replay buffer for its inputs and its update ratio
    (`UpdateSchedule`, with `min_buffer`); `act` picks ε-greedy actions among `num_actions` (by default the
    network's outputs)."""

    def __init__(
        self, net: nn.Sequential, learner: TDLearner, min_buffer: int = 0, num_actions: int | None = None
    ):
        layers = linear_layers(net)
        self.net, self.learner = net, learner
        config = learner.config
        self.buffer = ReplayBuffer(config.buffer_size, layers[0].in_features, multi_step=config.n_step > 1)
        self.windows = NStepWindows(config.n_step, config.gamma)
        self.schedule = UpdateSchedule(learner, self.buffer, config, min_buffer)
        self.num_actions = layers[-1].out_features if num_actions is None else num_actions

    @classmethod
    def on(cls, net: nn.Sequential, config: DQNConfig, min_buffer: int = 0) -> Agent:
        """`net` learnt by a `TDLearner`, its target network a copy of it."""
        return cls(net, TDLearner(net, copy.deepcopy(net), config), min_buffer)

    def act(
        self,
        obs: np.ndarray,
        eps: float | np.ndarray,
        rng: np.random.Generator,
        values: Callable[[torch.Tensor], torch.Tensor] | None = None,
    ) -> np.ndarray:
        """`runtime.dqn.epsilon_greedy` by the online network's Q-values, or by `values` of the obs."""
        net = self.learner.online if values is None else values
        return epsilon_greedy(net, obs, eps, self.num_actions, rng)

    def store(
        self,
        obs: np.ndarray,
        actions: np.ndarray,
        reward: np.ndarray,
        next_obs: np.ndarray,
        terminated: np.ndarray,
        done: np.ndarray,
    ) -> None:
        """One vectorised step into the buffer, as n-step transitions once their returns are complete."""
        self.windows.add(self.buffer, obs, actions, reward, next_obs, terminated, done)
