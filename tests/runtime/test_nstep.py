"""runtime.nstep: n-step transitions equal a hand computation (an episode that terminates inside the window,
a truncation inside it, two sub-envs interleaved), their targets bootstrap with γ^k, and n = 1 stores and
learns exactly what the one-step code does."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from runtime.dqn import DQNConfig, ReplayBuffer, TDLearner, mlp
from runtime.nstep import NStepWindows

GAMMA = 0.5  # powers of 1/2 and small integer rewards: every return below is exact in float32
REWARDS = np.array([[1.0, 2.0, 4.0, 8.0, 16.0], [3.0, 5.0, 7.0, 9.0, 11.0]])  # sub-env × step
TERMINATED = np.array([[0, 0, 0, 1, 0], [0, 0, 0, 0, 0]], dtype=bool)  # sub-env 0 reaches the goal at t = 3
TRUNCATED = np.array([[0, 0, 0, 0, 0], [0, 1, 0, 0, 0]], dtype=bool)  # sub-env 1's time limit at t = 1
# (sub-env, step) → (return, next state's step, terminated, k), worked out by hand for n = 3, γ = 1/2:
EXPECTED = {
    (1, 0): (3 + 0.5 * 5, 1, 0.0, 2),  # truncated at t = 1: bootstraps from t = 1's next state
    (1, 1): (5.0, 1, 0.0, 1),
    (0, 0): (1 + 0.5 * 2 + 0.25 * 4, 2, 0.0, 3),  # a full window
    (0, 1): (2 + 0.5 * 4 + 0.25 * 8, 3, 1.0, 3),  # terminated at t = 3: no bootstrap
    (0, 2): (4 + 0.5 * 8, 3, 1.0, 2),
    (0, 3): (8.0, 3, 1.0, 1),
    (1, 2): (7 + 0.5 * 9 + 0.25 * 11, 4, 0.0, 3),
}  # in the order stored: by step, then by sub-env, each sub-env's oldest first


def _trajectory(windows: NStepWindows, buffer: ReplayBuffer) -> None:
    """Two sub-envs, five steps; obs = (sub-env, step), next_obs = (sub-env, step + 0.5), action = step."""
    for t in range(REWARDS.shape[1]):
        obs = np.array([[e, t] for e in range(2)], dtype=np.float32)
        done = TERMINATED[:, t] | TRUNCATED[:, t]
        windows.add(buffer, obs, np.full(2, t), REWARDS[:, t], obs + [0, 0.5], TERMINATED[:, t], done)


def test_n_step_transitions_equal_the_hand_computation():
    buffer = ReplayBuffer(100, 2, multi_step=True)
    _trajectory(NStepWindows(3, GAMMA), buffer)
    rows = buffer.rows[: buffer.size].numpy()
    assert [(int(r[0]), int(r[1])) for r in rows] == list(EXPECTED)
    for (env, t), (ret, next_t, terminated, k) in EXPECTED.items():
        row = rows[[(int(r[0]), int(r[1])) for r in rows].index((env, t))]
        assert row[2:4].tolist() == [env, next_t + 0.5]  # the next state of the window's last step
        assert row[4:].tolist() == [t, ret, terminated, k]  # action, return, terminated, steps


def test_n_step_targets_bootstrap_with_gamma_to_the_k():
    buffer = ReplayBuffer(100, 2, multi_step=True)
    _trajectory(NStepWindows(3, GAMMA), buffer)
    online, target = mlp(2, (4,), 2), mlp(2, (4,), 2)
    with torch.no_grad():
        for net in (online, target):
            net[-1].weight.zero_()
            net[-1].bias.copy_(torch.tensor([10.0, 6.0]))  # max_a Q(s', a) = 10 everywhere
    learner = TDLearner(online, target, DQNConfig(gamma=GAMMA, n_step=3))
    (batch,) = buffer.sample(np.random.default_rng(0), 64)
    y = learner.targets(batch)
    for i in range(64):
        env, t = (int(v) for v in batch.obs[i])
        ret, _, terminated, k = EXPECTED[(env, t)]
        assert int(batch.steps[i]) == k
        assert y[i].item() == ret + GAMMA**k * (1 - terminated) * 10.0


def test_one_step_windows_store_what_the_buffer_stores():
    rng = np.random.default_rng(3)
    direct, windowed = ReplayBuffer(50, 3), ReplayBuffer(50, 3)
    windows = NStepWindows(1, 0.98)
    for _ in range(20):
        obs, next_obs = rng.standard_normal((2, 4, 3)).astype(np.float32)
        action, reward = rng.integers(0, 3, 4), rng.standard_normal(4) * 0.01
        terminated = rng.random(4) < 0.2
        done = terminated | (rng.random(4) < 0.2)
        direct.add(obs, action, reward, next_obs, terminated)
        windows.add(windowed, obs, action, reward, next_obs, terminated, done)
    assert torch.equal(direct.rows, windowed.rows) and direct.pos == windowed.pos
    (batch,) = windowed.sample(np.random.default_rng(0), 32)
    assert batch.steps is None


@pytest.mark.parametrize("double", [True, False])
def test_one_step_rows_of_a_multi_step_buffer_give_the_one_step_targets(double):
    torch.manual_seed(0)
    online, target = mlp(3, (8,), 2), mlp(3, (8,), 2)
    one, multi = ReplayBuffer(40, 3), ReplayBuffer(40, 3, multi_step=True)
    rng = np.random.default_rng(1)
    for _ in range(10):
        obs, next_obs = rng.standard_normal((2, 4, 3)).astype(np.float32)
        args = (obs, rng.integers(0, 2, 4), rng.standard_normal(4), next_obs, rng.random(4) < 0.3)
        one.add(*args)
        multi.add(*args)  # steps: 1 each
    (a,) = one.sample(np.random.default_rng(2), 32)
    (b,) = multi.sample(np.random.default_rng(2), 32)
    assert b.steps is not None and torch.equal(b.steps, torch.ones(32, dtype=torch.int64))
    config = DQNConfig(double_dqn=double)
    y_one = TDLearner(online, target, config).targets(a)
    assert torch.equal(TDLearner(online, target, DQNConfig(double_dqn=double, n_step=4)).targets(b), y_one)
    reference = a.reward + config.gamma * (1 - a.terminated) * target(a.next_obs).detach().gather(
        1, (online if double else target)(a.next_obs).argmax(1, keepdim=True)
    ).squeeze(1)
    torch.testing.assert_close(y_one, reference)
