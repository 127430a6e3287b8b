"""The graph curriculum without a MILP (`solver.subdag`) against the MILP it replaces (the stated model,
`solver.formulate.graph_problem` and its smallest-tasks tie-break) and against brute force: same kept paths,
same total mean jump, tie-break no worse; and it answers whenever no η bound binds."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solver import exhaustive, search, subdag
from solver.similarity import Scorer
from solver.tasks import with_chains
from tests.properties.test_solver_search import JUMP, instances

SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _rank(inst, configs) -> float:
    """The tie-break objective: Σ rank / domain size over the used slots' parameters."""
    total = 0.0
    for s, c in configs.items():
        for dom, v in zip(inst.slots[s].domains, c, strict=True):
            total += dom.index(v) / len(dom)
    return total


@SETTINGS
@given(instances(max_values=3), JUMP, st.integers(1, 4), st.sampled_from([None, 0.05, 0.15, 0.4]))
def test_min_plus_equals_the_milp(inst, jump, k, eta):
    limit = float("inf") if eta is None else eta
    got = subdag.best_subdag(inst, Scorer.of(inst, jump), limit, k)
    if eta is None and any(len(set(p.slots)) <= k for p in inst.paths):
        assert got is not None  # no η bound: always proven
    if got is None:
        return
    milp = search.graph(inst, jump, eta, k, backend="highs", method="milp")
    assert len(milp.kept) == len(got.kept)
    assert abs(milp.objective - got.total) <= 1e-7
    if milp.kept == got.kept:
        assert _rank(inst, got.configs) <= _rank(inst, milp.configs) + 1e-9
    brute = exhaustive.best_subdag(inst, jump, eta, k)
    assert brute is not None and len(brute.kept) == len(got.kept)
    assert abs(brute.objective - got.total) <= 1e-7


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(instances(max_values=2), JUMP, st.integers(1, 4))
def test_min_tasks_is_honoured(inst, jump, k):
    lo = min(k, 2)
    brute = exhaustive.best_subdag(inst, jump, None, k, min_tasks=lo)
    try:
        got = search.graph(inst, jump, None, k, min_tasks=lo)
    except search.SearchError:
        assert brute is None
        return
    assert brute is not None
    assert lo <= len(got.configs) <= k
    assert len(got.kept) == len(brute.kept)
    assert abs(got.objective - brute.objective) <= 1e-6


@settings(max_examples=20, deadline=None)
@given(instances(max_values=2))
def test_patterns_are_left_to_the_milp(inst):
    import dataclasses

    scorer = Scorer.of(inst, "smooth")
    assert subdag.best_subdag(inst, scorer, float("inf"), 4) is not None
    forbid = dataclasses.replace(inst, forbid=(((0, ">=", inst.params[0].hi),),))
    assert subdag.best_subdag(forbid, Scorer.of(forbid, "smooth"), float("inf"), 4) is None


@st.composite
def chained(draw):
    """A small random instance with chains of up to 2 or 3 tasks per node (`with_chains`) and max_tasks
    k ∈ [3, 6]: a quarter of them have more than the 12 paths whose every subset `best_subdag` once listed."""
    k = draw(st.integers(3, 6))
    inst = with_chains(
        draw(instances(max_params=2, min_layers=3, max_values=2)), draw(st.sampled_from([2, 3])), max_tasks=k
    )
    return inst, k


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(chained(), JUMP, st.sampled_from([None, 0.05, 0.15, 0.4]))
def test_chained_min_plus_equals_the_milp(case, jump, eta):
    inst, k = case
    limit = float("inf") if eta is None else eta
    got = subdag.best_subdag(inst, Scorer.of(inst, jump), limit, k)
    if eta is None and got is None:  # no η bound: proven unless the search for kept sets was too long
        fits = [i for i, p in enumerate(inst.paths) if len(set(p.slots)) <= k]
        assert subdag.kept_sets(inst, fits, k, len(inst.paths)) is None
    if got is None:
        return
    assert len(got.configs) <= k
    milp = search.graph(inst, jump, eta, k, backend="highs", method="milp")
    assert len(milp.kept) == len(got.kept)
    assert abs(milp.objective - got.total) <= 1e-7
    if milp.kept == got.kept:
        assert _rank(inst, got.configs) <= _rank(inst, milp.configs) + 1e-9
    if len(inst.paths) <= 10:  # brute force lists every subset of paths
        brute = exhaustive.best_subdag(inst, jump, eta, k)
        assert brute is not None and len(brute.kept) == len(got.kept)
        assert abs(brute.objective - got.total) <= 1e-7
