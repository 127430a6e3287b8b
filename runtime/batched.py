"""K independent DQN learners of one network shape updated in one call: `batched_update`.

`batched_update` is `runtime.dqn.TDLearner.update` (Double-DQN targets, n-step ones included, mean Huber
loss, the Linear/ReLU backward written out, gradient-norm clipping, one Adam step) for K learners whose
parameters are stacked over a leading K dimension (`StackedLearners`): each learner has its own online and
target network, its own batch of transitions, its own gradient norm and clip, its own Adam moments and
step count; the matmuls are `torch.baddbmm` / `torch.bmm` over K. Nothing is shared between learners but
the kernel calls.

Stacking moves the learners' state into the stack: each `TDLearner`'s online and target parameters and its
Adam moments become views of its row (`TDLearner.move_to`), so a stacked learner still acts, syncs its
target and takes single updates as before, and a batched update is seen by its learner at no copy.

Bitwise equal to K `TDLearner.update` calls, and a learner's result independent of the learners batched
with it, on the pinned kernels (`runtime.kernels`) when every matmul of the update is large enough for
torch's bmm to split it into the BLAS calls addmm/mm make (`bitwise_batchable`): torch runs a bmm whose
rows · columns · contraction is under `BMM_BLAS_MIN` in a loop of its own, equal to the BLAS result only to
float tolerance (tests/runtime/test_batched.py; docs/BENCHMARKS.md "Batched learners across seeds").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import torch

from runtime.adam import adam_step
from runtime.dqn import CLIP_EPS, Batch, TDLearner, bootstrap_discount

BMM_BLAS_MIN = 400  # torch's bmm below this many multiply-adds per matrix: its own loop, not the BLAS call


def bitwise_batchable(shapes: Sequence[tuple[int, int]], batch_size: int) -> bool:
    """Whether `batched_update` on layers of these (out, in) shapes and batches of `batch_size` transitions
    rounds as the single update does: every matmul of the update (forward on s and s', the weight
    gradients, the backward through the weights) is at least `batch_size · in · out` multiply-adds."""
    return all(batch_size * out_size * in_size >= BMM_BLAS_MIN for out_size, in_size in shapes)


@dataclass(frozen=True, slots=True)
class StackedBatch:
    """K learners' batches: `states` is (K, 2n, obs), each learner's obs stacked over its next_obs as in
    `runtime.dqn.Batch`; `action` (K, n) int64, `reward` and `terminated` (K, n), `steps` (K, n) int64 or
    None as the batches' (learners of one config: all have it or none does)."""

    states: torch.Tensor
    action: torch.Tensor
    reward: torch.Tensor
    terminated: torch.Tensor
    steps: torch.Tensor | None = None

    @classmethod
    def stack(cls, batches: Sequence[Batch]) -> StackedBatch:
        steps = [b.steps for b in batches if b.steps is not None]
        return cls(
            torch.stack([b.states for b in batches]),
            torch.stack([b.action for b in batches]),
            torch.stack([b.reward for b in batches]),
            torch.stack([b.terminated for b in batches]),
            torch.stack(steps) if steps else None,
        )


class StackedLearners:
    """K learners of one network shape and one config: each buffer is (K, P), row k learner k's flat
    parameters laid out as `runtime.dqn.FlatMLP.flat` (weight then bias, layer by layer). The learners'
    state moves into the rows (module docstring); their Adam step counts stay theirs (`TDLearner.steps`)."""

    def __init__(self, learners: Sequence[TDLearner]):
        if not learners:
            raise ValueError("no learners to stack")
        first = learners[0]
        for learner in learners[1:]:
            if learner.online.shapes != first.online.shapes or learner.config != first.config:
                raise ValueError("stacked learners must share their network shape and their config")
        self.learners = tuple(learners)
        self.shapes = first.online.shapes
        self.config = first.config
        self.gamma_powers = first.gamma_powers
        k, p = len(learners), first.online.flat.numel()
        self.online, self.target = torch.empty(k, p), torch.empty(k, p)
        self.exp_avg, self.exp_avg_sq = torch.empty(k, p), torch.empty(k, p)
        for i, learner in enumerate(learners):
            learner.move_to(self.online[i], self.target[i], self.exp_avg[i], self.exp_avg_sq[i])
        self.grad = torch.zeros_like(self.online)
        self.denom = torch.empty_like(self.online)
        self.weights, self.biases = self.views(self.online)
        self.target_weights, self.target_biases = self.views(self.target)
        self.grad_weights, self.grad_biases = self.views(self.grad)

    def __len__(self) -> int:
        return len(self.learners)

    @property
    def steps(self) -> list[int]:
        """The learners' Adam step counts."""
        return [learner.steps for learner in self.learners]

    def views(self, flat: torch.Tensor) -> tuple[list[torch.Tensor], list[torch.Tensor]]:
        """(K, out, in) weight and (K, out) bias views, in layer order, into a (K, P) buffer."""
        weights, biases, offset, k = [], [], 0, flat.shape[0]
        for out_features, in_features in self.shapes:
            size = out_features * in_features
            weights.append(flat[:, offset : offset + size].view(k, out_features, in_features))
            offset += size
            biases.append(flat[:, offset : offset + out_features])
            offset += out_features
        return weights, biases

    def sync_target(self) -> None:
        """Every learner's target ← its online network (one learner's: `learners[k].sync_target()`)."""
        self.target.copy_(self.online)


def _activations(
    weights: list[torch.Tensor], biases: list[torch.Tensor], x: torch.Tensor
) -> list[torch.Tensor]:
    out = [x]
    last = len(biases) - 1
    for i, (w, b) in enumerate(zip(weights, biases, strict=True)):
        h = torch.baddbmm(b.unsqueeze(1), out[-1], w.transpose(1, 2))
        out.append(h.relu_() if i < last else h)
    return out


def batched_update(learners: StackedLearners, batch: StackedBatch) -> torch.Tensor:
    """One `TDLearner.update` of each of the K learners on its own batch, in one pass over stacked tensors;
    returns the (K, 1) gradient norms before clipping."""
    config = learners.config
    k, n = batch.action.shape
    # forward: rows :n are s, rows n: are s' (one pass of the online network for both, as TDLearner)
    acts = _activations(learners.weights, learners.biases, batch.states)
    q = acts[-1]
    next_q = _activations(learners.target_weights, learners.target_biases, batch.states[:, n:])[-1]
    best = (q[:, n:] if config.double_dqn else next_q).argmax(2, keepdim=True)
    discount = bootstrap_discount(batch.terminated, batch.steps, config.gamma, learners.gamma_powers)
    y = torch.addcmul(batch.reward, discount, next_q.gather(2, best).squeeze_(2))
    action = batch.action.unsqueeze(2)
    dq = q[:, :n].gather(2, action).squeeze_(2).sub_(y).clamp_(-config.huber_delta, config.huber_delta)
    grad_out = torch.zeros(k, n, q.shape[2]).scatter_(2, action, dq.div_(n).unsqueeze_(2))
    # backward through Linear/ReLU, into the (K, P) gradient buffer
    for i in range(len(learners.weights) - 1, -1, -1):
        inputs = acts[i][:, :n]
        torch.bmm(grad_out.transpose(1, 2), inputs, out=learners.grad_weights[i])
        torch.sum(grad_out, 1, out=learners.grad_biases[i])
        if i > 0:
            grad_out = torch.ops.aten.threshold_backward(torch.bmm(grad_out, learners.weights[i]), inputs, 0)
    # per-learner gradient-norm clipping
    grad = learners.grad
    norm = torch.linalg.vector_norm(grad, dim=1, keepdim=True)
    grad.mul_((config.max_grad_norm / (norm + CLIP_EPS)).clamp_(max=1.0))
    # per-learner Adam step, each row with its own learner's step count
    for learner in learners.learners:
        learner.steps += 1
    adam_step(
        learners.online,
        grad,
        learners.exp_avg,
        learners.exp_avg_sq,
        learners.steps,
        config.lr,
        learners.denom,
    )
    return norm
