"""torch.optim.Adam's update (no weight decay, no amsgrad) written out on given tensors: `adam_step`.

Every learner of the runtime takes its Adam steps through `adam_step`: `runtime.dqn.TDLearner` on its flat
buffers, `runtime.batched` on K learners' stacked (K, P) buffers with one step count per row, and
`runtime.transfer.distill` on each parameter of its student. Constructing a `torch.optim.Adam` would import
torch._dynamo; the written-out update is the same arithmetic (tests/runtime/test_dqn.py,
tests/runtime/test_transfer.py compare them).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch

ADAM_BETAS = (0.9, 0.999)  # torch.optim.Adam's defaults
ADAM_EPS = 1e-8


def adam_step(
    param: torch.Tensor,
    grad: torch.Tensor,
    exp_avg: torch.Tensor,
    exp_avg_sq: torch.Tensor,
    steps: int | Sequence[int],
    lr: float,
    denom: torch.Tensor | None = None,
) -> None:
    """One Adam step of `param` along `grad`, in place, with the moments `exp_avg` and `exp_avg_sq`.

    `steps` is the step count this step makes (1 on the first step), or, for (K, P) buffers of K stacked
    learners, one count per row. `denom` is an optional buffer shaped like `param` for the denominator."""
    beta1, beta2 = ADAM_BETAS
    exp_avg.lerp_(grad, 1 - beta1)
    exp_avg_sq.mul_(beta2).addcmul_(grad, grad, value=1 - beta2)
    denom = torch.sqrt(exp_avg_sq, out=denom)
    if isinstance(steps, int):
        denom.div_((1 - beta2**steps) ** 0.5).add_(ADAM_EPS)
        param.addcdiv_(exp_avg, denom, value=-lr / (1 - beta1**steps))
        return
    root_bc2 = torch.tensor([(1 - beta2**s) ** 0.5 for s in steps]).unsqueeze_(1)
    step_size = torch.tensor([-lr / (1 - beta1**s) for s in steps]).unsqueeze_(1)
    denom.div_(root_bc2).add_(ADAM_EPS)
    # addcdiv's kernel computes param + (value · exp_avg) / denom: per-row values, the same operations
    param.add_(torch.mul(exp_avg, step_size).div_(denom))
