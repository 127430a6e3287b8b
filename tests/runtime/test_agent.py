"""`runtime.agent.Agent`: a learner, its replay buffer, its update ratio and ε-greedy acts."""

from __future__ import annotations

import numpy as np
import torch

from runtime.agent import Agent
from runtime.dqn import DQNConfig, TDLearner, mlp

CONFIG = DQNConfig(hidden=(8,), buffer_size=64, batch_size=4, learning_starts=8, num_envs=2)


def test_an_agent_on_a_network_learns_it_with_a_buffer_for_its_inputs():
    torch.manual_seed(0)
    net = mlp(5, CONFIG.hidden, 3)
    agent = Agent.on(net, CONFIG, min_buffer=CONFIG.batch_size)
    assert isinstance(agent.learner, TDLearner) and agent.net is net
    assert (agent.buffer.capacity, agent.buffer.obs_size, agent.num_actions) == (64, 5, 3)
    assert agent.schedule.learner is agent.learner and agent.schedule.buffer is agent.buffer
    assert agent.schedule.min_buffer == CONFIG.batch_size


def test_acting_greedily_takes_the_best_action_by_the_network_or_the_given_values():
    torch.manual_seed(1)
    agent = Agent.on(mlp(5, CONFIG.hidden, 3), CONFIG)
    obs = np.random.default_rng(0).normal(size=(6, 5)).astype(np.float32)
    greedy = agent.act(obs, 0.0, np.random.default_rng(0))
    np.testing.assert_array_equal(greedy, agent.net(torch.from_numpy(obs)).argmax(1).numpy())
    by_values = agent.act(obs, 0.0, np.random.default_rng(0), lambda x: -agent.learner.online(x))
    np.testing.assert_array_equal(by_values, agent.net(torch.from_numpy(obs)).argmin(1).numpy())
    explored = agent.act(obs, 1.0, np.random.default_rng(0))
    assert ((explored >= 0) & (explored < 3)).all()
