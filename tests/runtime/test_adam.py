"""The written-out Adam step: torch.optim.Adam's update, and per-row step counts equal to single steps."""

from __future__ import annotations

import torch

from runtime.adam import ADAM_BETAS, ADAM_EPS, adam_step


def _grads(steps: int, size: int, seed: int) -> list[torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    return [torch.randn(size, generator=g) for _ in range(steps)]


def test_adam_step_is_torch_adam():
    param = torch.randn(37, generator=torch.Generator().manual_seed(0))
    reference = torch.nn.Parameter(param.clone())
    optimizer = torch.optim.Adam([reference], lr=3e-3, betas=ADAM_BETAS, eps=ADAM_EPS)
    exp_avg, exp_avg_sq = torch.zeros_like(param), torch.zeros_like(param)
    for step, grad in enumerate(_grads(20, 37, 1), start=1):
        adam_step(param, grad, exp_avg, exp_avg_sq, step, 3e-3)
        reference.grad = grad.clone()
        optimizer.step()
        torch.testing.assert_close(param, reference.detach(), rtol=1e-6, atol=1e-7)


def test_per_row_step_counts_equal_single_steps_bitwise():
    """Rows of a stacked buffer at different step counts take the steps each would take alone."""
    rows, size, lr = 3, 130, 1e-3
    stacked = torch.randn(rows, size, generator=torch.Generator().manual_seed(2))
    singles = [row.clone() for row in stacked]
    moments = [(torch.zeros(size), torch.zeros(size)) for _ in range(rows)]
    exp_avg, exp_avg_sq, denom = torch.zeros(rows, size), torch.zeros(rows, size), torch.empty(rows, size)
    counts = [0, 4, 9]  # the rows' steps so far
    for _ in range(5):
        grad = torch.randn(rows, size, generator=torch.Generator().manual_seed(sum(counts)))
        counts = [c + 1 for c in counts]
        adam_step(stacked, grad, exp_avg, exp_avg_sq, counts, lr, denom)
        for k, (m, v) in enumerate(moments):
            adam_step(singles[k], grad[k], m, v, counts[k], lr)
    for k in range(rows):
        assert torch.equal(stacked[k], singles[k])
