"""Value transfer between curriculum tasks: copy (sequence) and the exact Σ β_i Q_i combination (graph).

`combine` stacks k source MLPs of equal depth into one wider MLP: the first layer's rows are the sources'
first layers one under another, every further hidden layer is block-diagonal, and the output layer is the
β-weighted concatenation with bias Σ β_i b_i. Each block computes exactly its source's hidden activations,
so Q_init(s, a) = Σ β_i Q_i(s, a) up to float rounding. The result is an ordinary (wider) MLP: all of its
weights, the zero off-diagonal blocks included, then train on the new task as usual.

Widths add up along the DAG, so `distill` brings a network back to the base width: a base-width MLP
regressed (MSE, Adam) onto the wide network's Q-values on given states. By default
(`DQNConfig.distill_before_training`) every Σβ·Q wider than the base width is distilled before its task
trains, on the replay states its sources kept; without it, only a finished task wider than
`DQNConfig.distill_width_factor` × the base width is distilled, on its own replay states, before it is handed
on (docs/runtime.md).
"""

from __future__ import annotations

import copy
from collections.abc import Sequence

import numpy as np
import torch
from torch import nn

from runtime.adam import adam_step
from runtime.dqn import hidden_widths, linear_layers, mlp


def combine(networks: Sequence[nn.Sequential], betas: Sequence[float]) -> nn.Sequential:
    """One MLP computing Σ β_i Q_i exactly. One network with β = 1 is a plain copy."""
    if len(networks) != len(betas) or not networks:
        raise ValueError("combine needs one β per source network, and at least one network")
    if len(networks) == 1 and float(betas[0]) == 1.0:
        return copy.deepcopy(networks[0])
    layer_lists = [linear_layers(net) for net in networks]
    depth = len(layer_lists[0])
    if any(len(layers) != depth for layers in layer_lists):
        raise ValueError("source networks must have the same number of layers")
    inputs, outputs = layer_lists[0][0].in_features, layer_lists[0][-1].out_features
    if any(ls[0].in_features != inputs or ls[-1].out_features != outputs for ls in layer_lists):
        raise ValueError("source networks must have the same input and output sizes")
    widths = [sum(ls[d].out_features for ls in layer_lists) for d in range(depth - 1)]
    out = mlp(inputs, widths, outputs)
    new_layers = linear_layers(out)
    with torch.no_grad():
        for d, layer in enumerate(new_layers):
            sources = [ls[d] for ls in layer_lists]
            if d == 0:
                layer.weight.copy_(torch.cat([s.weight for s in sources], 0))
                layer.bias.copy_(torch.cat([s.bias for s in sources], 0))
            elif d < depth - 1:
                layer.weight.copy_(torch.block_diag(*[s.weight for s in sources]))
                layer.bias.copy_(torch.cat([s.bias for s in sources], 0))
            else:
                layer.weight.copy_(torch.cat([b * s.weight for b, s in zip(betas, sources, strict=True)], 1))
                layer.bias.copy_(sum(b * s.bias for b, s in zip(betas, sources, strict=True)))
    return out


def needs_distillation(net: nn.Sequential, base_hidden: Sequence[int], width_factor: float) -> bool:
    return any(w > width_factor * b for w, b in zip(hidden_widths(net), base_hidden, strict=True))


def distill(
    teacher: nn.Sequential,
    states: np.ndarray,
    hidden: Sequence[int],
    seed: int,
    steps: int,
    batch_size: int,
    lr: float = 1e-3,
) -> nn.Sequential:
    """A base-width MLP trained (MSE, Adam) to reproduce the teacher's Q-values on the given states."""
    layers = linear_layers(teacher)
    gen = torch.Generator().manual_seed(seed)
    with torch.random.fork_rng():
        torch.manual_seed(seed)
        student = mlp(layers[0].in_features, hidden, layers[-1].out_features)
    x_all = torch.from_numpy(np.ascontiguousarray(states, dtype=np.float32))
    with torch.no_grad():
        y_all = teacher(x_all)
    params = list(student.parameters())
    moments = [(torch.zeros_like(p), torch.zeros_like(p)) for p in params]
    for step in range(1, steps + 1):
        idx = torch.randint(0, len(x_all), (batch_size,), generator=gen)
        loss = nn.functional.mse_loss(student(x_all[idx]), y_all[idx])
        grads = torch.autograd.grad(loss, params)
        with torch.no_grad():
            for p, g, (m, v) in zip(params, grads, moments, strict=True):
                adam_step(p, g, m, v, step, lr)
    return student
