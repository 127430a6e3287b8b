"""DQN pieces: the flat update equals the autograd + torch.optim.Adam reference, terminal masking, the ε
schedule, the ring buffer, options."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch
from torch import nn

from runtime.adam import ADAM_BETAS, ADAM_EPS
from runtime.dqn import (
    Batch,
    DQNConfig,
    FlatMLP,
    ReplayBuffer,
    TDLearner,
    epsilon,
    epsilon_greedy,
    mlp,
    network_from_state,
    network_state,
)


def _batch(n: int = 64, obs: int = 6, actions: int = 3, seed: int = 0, reward_scale: float = 1.0) -> Batch:
    g = torch.Generator().manual_seed(seed)
    return Batch(
        states=torch.randn(2 * n, obs, generator=g),
        action=torch.randint(0, actions, (n,), generator=g),
        reward=torch.randn(n, generator=g) * reward_scale,
        terminated=(torch.rand(n, generator=g) < 0.3).float(),
    )


def _reference_loss(online: nn.Module, target: nn.Module, batch: Batch, config: DQNConfig) -> torch.Tensor:
    """The learning rule with autograd: Huber(Q(s, a), r + γ·(1 − terminated)·Q_target(s', a*))."""
    q = online(batch.obs).gather(1, batch.action.unsqueeze(1)).squeeze(1)
    with torch.no_grad():
        next_q = target(batch.next_obs)
        chooser = online(batch.next_obs) if config.double_dqn else next_q
        bootstrap = next_q.gather(1, chooser.argmax(1, keepdim=True)).squeeze(1)
        y = batch.reward + config.gamma * (1.0 - batch.terminated) * bootstrap
    return nn.functional.huber_loss(q, y, delta=config.huber_delta)


def _reference_step(
    online: nn.Module, target: nn.Module, optimizer: torch.optim.Optimizer, batch: Batch, config: DQNConfig
) -> None:
    loss = _reference_loss(online, target, batch, config)
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    nn.utils.clip_grad_norm_(online.parameters(), config.max_grad_norm)
    optimizer.step()


@pytest.mark.parametrize(
    ("hidden", "double", "max_grad_norm", "reward_scale"),
    [
        ((32, 32), True, 10.0, 1.0),  # |q − y| mostly below δ: the quadratic part, no clipping
        ((32, 32), False, 10.0, 1.0),
        ((16, 8, 4), True, 0.05, 20.0),  # the linear part of the Huber loss and active clipping
        ((24,), True, 10.0, 20.0),
    ],
)
def test_update_matches_autograd_and_torch_adam(hidden, double, max_grad_norm, reward_scale):
    torch.manual_seed(0)
    config = DQNConfig(lr=1e-2, double_dqn=double, max_grad_norm=max_grad_norm)
    ref_online, ref_target = mlp(6, hidden, 3), mlp(6, hidden, 3)
    online, target = copy.deepcopy(ref_online), copy.deepcopy(ref_target)
    optimizer = torch.optim.Adam(ref_online.parameters(), lr=config.lr, betas=ADAM_BETAS, eps=ADAM_EPS)
    learner = TDLearner(online, target, config)
    for step in range(12):
        batch = _batch(seed=step, reward_scale=reward_scale)
        _reference_step(ref_online, ref_target, optimizer, batch, config)
        learner.update(batch)
        if step == 0:  # the clipped gradient of the first step, parameter by parameter
            weights, biases = learner.online.views(learner.grad)
            got = [t for pair in zip(weights, biases, strict=True) for t in pair]
            for g, p in zip(got, ref_online.parameters(), strict=True):
                torch.testing.assert_close(g, p.grad, rtol=1e-5, atol=1e-7)
        if step == 5:
            ref_target.load_state_dict(ref_online.state_dict())
            learner.sync_target()
        # the module itself holds the learner's parameters
        for (name, p), q in zip(ref_online.named_parameters(), online.parameters(), strict=True):
            torch.testing.assert_close(q, p, rtol=1e-5, atol=1e-6, msg=f"step {step}: {name}")
    x = torch.randn(20, 6)
    torch.testing.assert_close(learner.online(x), ref_online(x).detach(), rtol=1e-5, atol=1e-5)


def test_gradient_equals_autograd_gradient_before_clipping():
    torch.manual_seed(2)
    config = DQNConfig(max_grad_norm=1e9, lr=1e-3)  # the gradient is read before the step: any lr
    online, target = mlp(6, (16, 16), 3), mlp(6, (16, 16), 3)
    batch = _batch(reward_scale=5.0)
    loss = _reference_loss(online, target, batch, config)
    expected = torch.autograd.grad(loss, list(online.parameters()))
    learner = TDLearner(online, target, config)
    learner.update(batch)
    weights, biases = learner.online.views(learner.grad)
    got = [t for pair in zip(weights, biases, strict=True) for t in pair]
    for g, e in zip(got, expected, strict=True):
        torch.testing.assert_close(g, e, rtol=1e-5, atol=1e-7)


def test_one_update_reduces_td_loss_on_fixed_batch():
    torch.manual_seed(0)
    config = DQNConfig(lr=1e-4)
    online, target = mlp(6, (32, 32), 3), mlp(6, (32, 32), 3)
    batch = _batch()
    learner = TDLearner(online, target, config)
    before = _reference_loss(online, target, batch, config).item()
    learner.update(batch)
    assert _reference_loss(online, target, batch, config).item() < before


@pytest.mark.parametrize("double", [True, False])
def test_terminal_transitions_do_not_bootstrap(double):
    torch.manual_seed(1)
    online, target = mlp(4, (8,), 2), mlp(4, (8,), 2)
    with torch.no_grad():
        target[-1].bias.fill_(100.0)  # large bootstrap values make any leak obvious
    batch = Batch(
        states=torch.cat([torch.zeros(2, 4), torch.ones(2, 4)]),
        action=torch.zeros(2, dtype=torch.int64),
        reward=torch.tensor([1.0, 1.0]),
        terminated=torch.tensor([1.0, 0.0]),
    )
    y = TDLearner(online, target, DQNConfig(gamma=0.9, double_dqn=double)).targets(batch)
    assert y[0].item() == pytest.approx(1.0)  # terminated: reward only
    assert y[1].item() > 50.0  # not terminated (e.g. truncated): bootstraps


def test_flat_network_is_the_module():
    torch.manual_seed(3)
    net = mlp(5, (7, 3), 2)
    x = torch.randn(10, 5)
    expected = net(x).detach()
    flat = FlatMLP(net)
    torch.testing.assert_close(flat(x), expected)
    flat.flat.add_(0.5)
    torch.testing.assert_close(net(x).detach(), flat(x))
    assert not torch.allclose(flat(x), expected)
    assert torch.equal(network_from_state(network_state(net))(x), net(x))


def test_epsilon_greedy_is_greedy_at_zero_and_uniform_at_one():
    torch.manual_seed(4)
    net = FlatMLP(mlp(3, (8,), 4))
    obs = np.random.default_rng(0).standard_normal((500, 3)).astype(np.float32)
    greedy = net(torch.from_numpy(obs)).argmax(1).numpy()
    rng = np.random.default_rng(1)
    assert np.array_equal(epsilon_greedy(net, obs, 0.0, 4, rng), greedy)
    assert set(epsilon_greedy(net, obs, 1.0, 4, rng).tolist()) == {0, 1, 2, 3}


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
        buf.add(obs, np.array([step, step]), np.full(2, 10.0 * step), obs + 1, np.array([0.0, 1.0]))
    assert buf.size == 5
    assert sorted(buf.states()[:, 0].tolist()) == [0, 1, 1, 2, 2]  # the oldest step-0 row was overwritten
    batches = buf.sample(np.random.default_rng(0), 16, count=3)
    assert len(batches) == 3
    for batch in batches:
        assert batch.obs.shape == (16, 2) and batch.states.shape == (32, 2)
        assert torch.all(batch.next_obs == batch.obs + 1)
        assert batch.action.dtype == torch.int64
        assert torch.equal(batch.action.float(), batch.obs[:, 0])
        assert torch.equal(batch.reward, 10.0 * batch.obs[:, 0])
        assert set(batch.terminated.tolist()) <= {0.0, 1.0}


def test_options_override_defaults_and_reject_unknown_names():
    config = DQNConfig.from_options({"lr": "0.0005", "hidden": [32, 16], "double_dqn": 0})
    assert config.lr == 5e-4 and config.hidden == (32, 16) and config.double_dqn is False
    assert DQNConfig.from_options({"hidden": "32x16"}).hidden == (32, 16)
    with pytest.raises(ValueError, match="unknown training option"):
        DQNConfig.from_options({"learning_rate": 1.0})


def test_fairness_and_stopping_options_from_the_plan_or_the_command_line():
    default = DQNConfig.from_options({})
    assert default.distill_before_training and default.drop_failed_sources and default.plateau_stop
    control = DQNConfig.from_options({"eps_start_transfer": "1.0", "distill_before_training": "false"})
    assert control.eps_start_transfer == 1.0 and control.distill_before_training is False
    assert epsilon(control, 0, transferred=True) == epsilon(control, 0, transferred=False) == 1.0
    assert (
        DQNConfig.from_options({"plateau_stop": False, "drop_failed_sources": "0"}).drop_failed_sources
        is False
    )
    assert DQNConfig.from_options({"plateau_window": "4", "plateau_min_delta": 0.1}).plateau_window == 4
    with pytest.raises(ValueError, match="true or false"):
        DQNConfig.from_options({"plateau_stop": "maybe"})
    with pytest.raises(ValueError, match="plateau_window"):
        DQNConfig.from_options({"plateau_window": 0})
