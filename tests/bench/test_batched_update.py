"""runtime.batched through bench/batched_update.py's checks: one batched update of K learners equals K
`TDLearner.update` calls (bitwise where `bitwise_batchable` says so), and a learner's result does not depend
on the learners batched with it."""

from __future__ import annotations

import pytest

from bench.batched_update import NUM_ACTIONS, OBS_SIZE, check_against_single, check_independence
from runtime.batched import bitwise_batchable
from runtime.dqn import DQNConfig


@pytest.mark.parametrize(
    ("k", "batch_size", "hidden", "max_grad_norm", "double_dqn", "bitwise"),
    [
        (3, 128, (64, 64), 0.095, True, True),  # the shipped network and batch
        (4, 32, (64, 64), 0.095, False, True),
        (3, 128, (16, 8, 4), 0.15, True, True),  # three hidden layers
        # the target net's last layer on 16 rows is 16·4·5 = 320 multiply-adds, under the 400 where torch's
        # bmm uses its own loop instead of the BLAS call addmm makes: equal to float tolerance, not to the bit
        (3, 16, (16, 8, 4), 0.2, True, False),
    ],
)
def test_batched_update_equals_the_single_updates(k, batch_size, hidden, max_grad_norm, double_dqn, bitwise):
    config = DQNConfig(max_grad_norm=max_grad_norm, double_dqn=double_dqn)
    result = check_against_single(k, 4, batch_size, hidden, config, sync_every=2)
    assert 0 < result.clipped < result.learner_updates  # in one update some learners are clipped, some not
    assert result.max_abs_diff <= 1e-6
    widths = (OBS_SIZE, *hidden, NUM_ACTIONS)
    shapes = list(zip(widths[1:], widths[:-1], strict=True))
    assert bitwise_batchable(shapes, batch_size) == bitwise  # the predicate the lockstep driver relies on
    if bitwise:  # the same kernels per learner (observed on this project's pinned AVX2 kernels)
        assert result.bitwise


@pytest.mark.parametrize(
    ("batch_size", "hidden", "max_grad_norm"), [(64, (64, 64), 0.095), (16, (16, 8, 4), 0.2)]
)
def test_a_learner_does_not_depend_on_the_others_in_its_batch(batch_size, hidden, max_grad_norm):
    result = check_independence(5, 4, batch_size, hidden, DQNConfig(max_grad_norm=max_grad_norm))
    assert 0 < result.clipped < result.learner_updates
    assert result.bitwise  # to the bit, also where the batched and the single updates differ in rounding
