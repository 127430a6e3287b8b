"""The per-parameter pieces of a min-plus pass: a position's listed values with their scores, and the jump
table between two positions.

A slot's configurations are a product of per-parameter sets and a jump is a sum of per-parameter terms, so
the exact passes (`solver.dag`'s forward / backward passes, `solver.subdag`'s min-sum elimination) work one
parameter at a time over these layers and tables. A table is counted against `WORK_LIMIT` before it is built.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solver.instance import WORK_LIMIT, Instance, LimitExceeded, listed
from solver.similarity import Scorer, param_score


@dataclass(frozen=True, slots=True)
class ParamLayer:
    values: np.ndarray  # the parameter's allowed initial values at this position
    t: np.ndarray  # their scores on initial states
    g: np.ndarray  # the scores of the goal values they lead to


def param_layers(instance: Instance, slot: int | None) -> tuple[ParamLayer, ...]:
    """Per parameter, the layer of a slot (None: the target)."""
    out = []
    for j, p in enumerate(instance.params):
        if slot is None:
            vals = np.array([instance.target_initial[j]])
            goals = np.array([instance.target_goal[j]])
        else:
            s = instance.slots[slot]
            vals = np.asarray(listed(s.domains[j], "the min-plus pass"), dtype=float)
            op = s.goal[j]
            goals = np.full_like(vals, op.value) if op.is_set else vals + op.value
        out.append(ParamLayer(vals, param_score(vals, p), param_score(goals, p, True)))
    return tuple(out)


def pair_jumps(scorer: Scorer, j: int, a: ParamLayer, b: ParamLayer) -> np.ndarray:
    """Parameter j's jump term from every value of layer a (rows) to every value of layer b (columns)."""
    if len(a.values) * len(b.values) > WORK_LIMIT:  # counted before the table is built
        raise LimitExceeded(
            f"a min-plus table of {len(a.values):,} × {len(b.values):,} values exceeds the work limit of"
            f" {WORK_LIMIT:,} entries",
            "curriculum.samples_per_node",
            "lower `samples_per_node`, or narrow the ranges",
        )
    return scorer.param_jump(j, a.t[:, None], a.g[:, None], b.t[None, :], b.g[None, :])
