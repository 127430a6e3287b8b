"""What a task's Q-network starts from: Σ β Q* of the sources it keeps (`transfer.combine`; one source with
β = 1 is a copy), or scratch when it has none.

A source that missed its threshold (budget spent, or its curve plateaued) with a final rolling success below
`DQNConfig.failed_source_floor` learned nothing worth handing on: it is left out of that sum and the β of the
others are rescaled to the same total (`DQNConfig.drop_failed_sources`); a task whose sources all failed so
starts from scratch. A source that missed its threshold but reached the floor is handed on. A Σβ·Q wider than
the base width is distilled to it before the task trains, on the replay states its sources kept
(`DQNConfig.distill_before_training`, `distill_states`), so every task trains a base-width network.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from agcl_dsl.plan import Plan
from runtime.checkpoints import CurriculumError
from runtime.dqn import DQNConfig, network_from_state, network_state
from runtime.train import SourceUse, TaskOutcome
from runtime.transfer import combine, needs_distillation


@dataclass(frozen=True, slots=True)
class InitialNetwork:
    """What a task starts from: Σ β Q* of the sources it keeps (None: from scratch), how each in-edge was
    used, and the states to distil the sum on when it is wider than the base width (None otherwise)."""

    network: dict[str, Any] | None
    sources: tuple[SourceUse, ...]
    states: np.ndarray | None


def source_weights(
    plan: Plan, vid: str, finished: dict[str, TaskOutcome], drop_failed: bool, floor: float = 0.0
) -> tuple[SourceUse, ...]:
    """The vertex's in-edges (by source id) with the weight each enters Σβ·Q with: a source that missed its
    threshold with a final success below `floor` is dropped (weight 0) when `drop_failed`, and the kept β are
    rescaled to the plan's total."""
    edges = sorted(plan.curriculum.in_edges(vid), key=lambda e: e.src)

    def failed_outright(src: str) -> bool:
        res = finished[src].result
        return not res.reached_threshold and res.final_success < floor

    failed = {e.src for e in edges if drop_failed and failed_outright(e.src)}
    total = sum(e.beta for e in edges)
    kept = sum(e.beta for e in edges if e.src not in failed)
    scale = total / kept if kept > 0 else 1.0
    return tuple(
        SourceUse(e.src, e.beta, 0.0 if e.src in failed else e.beta * scale, e.src in failed) for e in edges
    )


def transfer_init(
    plan: Plan, vid: str, finished: dict[str, TaskOutcome], scratch: bool, config: DQNConfig
) -> InitialNetwork:
    """The vertex's initial network under `config` (the module docstring)."""
    if scratch or not plan.curriculum.in_edges(vid):
        return InitialNetwork(None, (), None)
    uses = source_weights(plan, vid, finished, config.drop_failed_sources, config.failed_source_floor)
    kept = [u for u in uses if not u.dropped]
    if not kept:
        return InitialNetwork(None, uses, None)
    net = combine([network_from_state(finished[u.vertex_id].network) for u in kept], [u.weight for u in kept])
    states = None
    if config.distill_before_training and needs_distillation(net, config.hidden, 1.0):
        samples = [finished[u.vertex_id].states for u in kept]
        missing = [u.vertex_id for u, sample in zip(kept, samples, strict=True) if sample is None]
        if missing:
            raise CurriculumError(
                f"cannot distil the initial network of {vid!r}: the checkpoints of {missing} hold no replay "
                "states (written by an older agcl); start the run afresh"
            )
        states = np.concatenate(samples)
    return InitialNetwork(network_state(net), uses, states)


def initial_network(
    plan: Plan, vid: str, finished: dict[str, TaskOutcome], scratch: bool
) -> dict[str, Any] | None:
    """Σ β Q* of all the vertex's sources, failed or not (network_state), or None for a task without any."""
    keep_all = DQNConfig(drop_failed_sources=False, distill_before_training=False)
    return transfer_init(plan, vid, finished, scratch, keep_all).network
