"""Wide integer ranges (`solver.instance.IntRange`) against the listed values they stand for: the exact
descent of `solver.intervals.refine` reaches the brute-force optimum from any start, and the sequence and
graph curricula of an instance whose domains are intervals equal those of the same instance listed."""

from __future__ import annotations

import dataclasses

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solver import exhaustive, search
from solver.instance import Instance, IntRange, int_domain
from solver.intervals import refine
from solver.similarity import Scorer
from tests.properties.test_solver_search import JUMP, instances

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
LINEAR = ("linear",)  # intervals are the linear scale's; the log scale lists every value (test_scale.py)


def _wide(inst: Instance) -> Instance:
    """The same instance with every domain an IntRange (the strategy's domains are consecutive integers)."""
    slots = tuple(
        dataclasses.replace(s, domains=tuple(IntRange.of(int(d[0]), int(d[-1])) for d in s.domains))
        for s in inst.slots
    )
    return dataclasses.replace(inst, slots=slots)


def test_int_range_is_the_listed_sequence():
    r = IntRange.of(3, 12, [5, 7, 40])
    values = [3.0, 4.0, 6.0, 8.0, 9.0, 10.0, 11.0, 12.0]
    assert list(r) == values and len(r) == len(values)
    assert [r[i] for i in range(len(r))] == values and r[-1] == 12.0
    assert [r.index(v) for v in values] == list(range(len(values)))
    assert 5.0 not in r and 6.0 in r and 6.5 not in r
    assert int_domain(0, 9, (4,), limit=10) == tuple(float(v) for v in range(10) if v != 4)
    assert int_domain(0, 10, (4,), limit=10) == IntRange(0, 10, (4,))


@SETTINGS
@given(instances(max_values=5, max_layers=3, scales=LINEAR), JUMP, st.data())
def test_descent_reaches_the_brute_force_optimum_from_any_start(inst, jump, data):
    wide = _wide(inst)
    scorer = Scorer.of(wide, jump)
    path = data.draw(st.integers(0, len(inst.paths) - 1))
    slots = inst.paths[path].slots
    start = {s: tuple(data.draw(st.sampled_from(d)) for d in inst.slots[s].domains) for s in set(slots)}
    got = refine(wide, scorer, (path,), start)
    brute = min(v for (i, _), v in exhaustive.score_all(inst, jump).items() if i == path)
    mean = scorer.mean_jump(path, tuple(got[s] for s in slots))
    refined_all = all(
        not (p.goal_target == 0 and any(not s.goal[j].is_set and s.goal[j].value < 0 for s in inst.slots))
        for j, p in enumerate(inst.params)
    )
    if refined_all:  # every parameter met the descent's conditions: the optimum, not just an improvement
        assert abs(mean - brute) <= 1e-9
    assert all(got[s][j] in inst.slots[s].domains[j] for s in got for j in range(len(inst.params)))


@SETTINGS
@given(instances(max_values=4, scales=LINEAR), JUMP)
def test_wide_sequence_equals_the_listed_exhaustive_argmin(inst, jump):
    ex = exhaustive.sequence(inst, jump)
    listed = search.sequence(inst, jump)
    for method in ("auto", "milp"):  # the per-parameter descent, and the MILP refined by it
        got = search.sequence(_wide(inst), jump, backend="highs", method=method)
        assert abs(got.score - ex.score) <= 1e-7
        assert (got.path, got.configs) == (ex.path, ex.configs)
        if method == "auto":
            assert got.tie == listed.tie


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(instances(max_values=3, scales=LINEAR), JUMP, st.integers(1, 4))
def test_wide_graph_equals_the_listed_brute_force(inst, jump, k):
    brute = exhaustive.best_subdag(inst, jump, None, k)
    try:
        got = search.graph(_wide(inst), jump, None, k, backend="highs")
    except search.SearchError:
        assert brute is None
        return
    assert brute is not None
    if all(p.target and p.goal_target for p in inst.params):  # the descent's conditions hold: no MILP
        assert got.backend == "min-plus"
    assert len(got.kept) == len(brute.kept)
    assert abs(got.objective - brute.objective) <= 1e-7


def _holed(inst: Instance, wide: bool) -> Instance:
    """Every domain of 3 or more values without its middle value (a `!=` exclusion), listed or an interval."""

    def hole(d):
        lo, hi = int(d[0]), int(d[-1])
        gap = (lo + hi) // 2 if hi - lo >= 2 else None
        if wide:
            return IntRange.of(lo, hi, () if gap is None else (gap,))
        return tuple(float(v) for v in range(lo, hi + 1) if v != gap)

    slots = tuple(dataclasses.replace(s, domains=tuple(hole(d) for d in s.domains)) for s in inst.slots)
    return dataclasses.replace(inst, slots=slots)


@SETTINGS
@given(instances(max_values=5, scales=LINEAR), JUMP)
def test_ranges_with_holes_go_to_the_milp_and_keep_its_optimum(inst, jump):
    ex = exhaustive.sequence(_holed(inst, False), jump)
    got = search.sequence(_holed(inst, True), jump, backend="highs")
    assert abs(got.score - ex.score) <= 1e-7
