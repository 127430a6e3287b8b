"""The exhaustive algorithm's refusal above its limit, and the meet-in-the-middle counter of the η-DAG."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from solver import dag, exhaustive
from solver.instance import GoalOp, Instance, ParamSpec, PathSpec, Slot


def _chain(length: int, values: int) -> Instance:
    p = (ParamSpec("a.x", "int", 0.0, float(values - 1), float(values - 1), 0.0),)
    dom = (tuple(float(v) for v in range(values)),)
    slots = tuple(Slot(k + 1, tuple(range(k + 2)), (), dom, (GoalOp(False, 0.0),)) for k in range(length))
    path = PathSpec(tuple(range(length + 2)), ("e",) * (length + 1), tuple(range(length)))
    return Instance(p, slots, (path,), (float(values - 1),), (0.0,), (length + 1,))


def test_refuses_above_the_stated_limit():
    big = _chain(6, 10)  # 10^6 candidates
    assert big.num_candidates() > exhaustive.EXHAUSTIVE_LIMIT
    with pytest.raises(exhaustive.ExhaustiveLimitError, match="limit of 200000"):
        exhaustive.sequence(big, "smooth")
    small = _chain(3, 10)
    assert exhaustive.sequence(small, "smooth").score == pytest.approx(dag.best_score(small, "smooth"))


def test_merge_counts_kept_candidates():
    inst = _chain(2, 3)
    scores = exhaustive.score_all(inst, "smooth")
    assert len(scores) == 9
    merged = exhaustive.merge(inst, scores, max(scores.values()))
    assert merged.kept == 9 and len(merged.edges) == 3 * 3 + 3


@pytest.mark.parametrize("seed", range(5))
def test_count_at_most_equals_brute_force(seed):
    rng = np.random.default_rng(seed)
    terms = [rng.random(int(rng.integers(1, 5))).reshape(-1, 1) for _ in range(4)]
    threshold = float(rng.uniform(0.5, 3.0))
    brute = sum(sum(c) <= threshold for c in itertools.product(*(t.ravel() for t in terms)))
    assert dag.count_at_most(terms, threshold) == brute
