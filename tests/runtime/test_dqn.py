"""DQN pieces: the update lowers the TD loss, terminal masking, the ε schedule, the ring buffer, options."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from runtime.dqn import (
    Batch,
    DQNConfig,
    ReplayBuffer,
    epsilon,
    make_optimizer,
    mlp,
    network_from_state,
    network_state,
    td_loss,
    td_targets,
    td_update,
)


def _batch(n: int = 64, obs: int = 6, actions: int = 3, seed: int = 0) -> Batch:
    g = torch.Generator().manual_seed(seed)
    return Batch(
        obs=torch.randn(n, obs, generator=g),
        action=torch.randint(0, actions, (n,), generator=g),
        reward=torch.randn(n, generator=g),
        next_obs=torch.randn(n, obs, generator=g),
        terminated=(torch.rand(n, generator=g) < 0.3).float(),
    )


def test_one_update_reduces_td_loss_on_fixed_batch():
    torch.manual_seed(0)
    config = DQNConfig(lr=1e-3)
    online, target = mlp(6, (32, 32), 3), mlp(6, (32, 32), 3)
    batch = _batch()
    optimizer = make_optimizer(online, config)
    before = td_loss(online, target, batch, config).item()
    reported = td_update(online, target, optimizer, batch, config)
    after = td_loss(online, target, batch, config).item()
    assert reported == pytest.approx(before)
    assert after < before


@pytest.mark.parametrize("double", [True, False])
def test_terminal_transitions_do_not_bootstrap(double):
    torch.manual_seed(1)
    online, target = mlp(4, (8,), 2), mlp(4, (8,), 2)
    with torch.no_grad():
        target[-1].bias.fill_(100.0)  # large bootstrap values make any leak obvious
    batch = Batch(
        obs=torch.zeros(2, 4),
        action=torch.zeros(2, dtype=torch.int64),
        reward=torch.tensor([1.0, 1.0]),
        next_obs=torch.ones(2, 4),
        terminated=torch.tensor([1.0, 0.0]),
    )
    y = td_targets(online, target, batch, gamma=0.9, double=double)
    assert y[0].item() == pytest.approx(1.0)  # terminated: reward only
    assert y[1].item() > 50.0  # not terminated (e.g. truncated): bootstraps


def test_epsilon_decays_linearly_then_stays():
    config = DQNConfig(eps_start=1.0, eps_start_transfer=0.5, eps_end=0.1, eps_decay=100)
    assert epsilon(config, 0, transferred=False) == pytest.approx(1.0)
    assert epsilon(config, 50, transferred=False) == pytest.approx(0.55)
    assert epsilon(config, 1000, transferred=False) == pytest.approx(0.1)
    assert epsilon(config, 0, transferred=True) == pytest.approx(0.5)


def test_replay_buffer_wraps_and_keeps_latest():
    buf = ReplayBuffer(5, 2)
    for step in range(3):
        obs = np.full((2, 2), step, np.float32)
        buf.add(obs, np.array([step, step]), np.zeros(2), obs + 1, np.zeros(2))
    assert buf.size == 5
    assert sorted(buf.action.tolist()) == [0, 1, 1, 2, 2]  # the oldest step-0 row was overwritten
    batch = buf.sample(np.random.default_rng(0), 16)
    assert batch.obs.shape == (16, 2)
    assert torch.all(batch.next_obs == batch.obs + 1)


def test_options_override_defaults_and_reject_unknown_names():
    config = DQNConfig.from_options({"lr": "0.0005", "hidden": [32, 16], "double_dqn": 0})
    assert config.lr == 5e-4 and config.hidden == (32, 16) and config.double_dqn is False
    assert DQNConfig.from_options({"hidden": "32x16"}).hidden == (32, 16)
    with pytest.raises(ValueError, match="unknown training option"):
        DQNConfig.from_options({"learning_rate": 1.0})


def test_network_state_round_trips():
    net = mlp(5, (7, 3), 2)
    clone = network_from_state(network_state(net))
    x = torch.randn(10, 5)
    assert torch.equal(net(x), clone(x))
