"""Properties of the jump scores: `smooth` does not telescope, and a monotone, evenly spaced curriculum beats
every non-monotone one with the same endpoints; `paper` telescopes."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from solver.instance import GoalOp, Instance, ParamSpec, PathSpec, Slot
from solver.similarity import Scorer


@st.composite
def even_curricula(draw):
    """A path of m slots over full ranges and an evenly spaced, monotone choice ending at the target."""
    m = draw(st.integers(1, 4))
    n_params = draw(st.integers(1, 3))
    starts = [draw(st.integers(0, 3)) for _ in range(n_params)]
    steps = [draw(st.integers(0, 3)) for _ in range(n_params)]
    his = [a + (m + 1) * d for a, d in zip(starts, steps, strict=True)]
    params = tuple(
        ParamSpec(f"c{j}.p", "int", 0.0, float(max(hi, 1)), float(hi), float(hi)) for j, hi in enumerate(his)
    )
    domains = tuple(tuple(float(v) for v in range(int(p.hi) + 1)) for p in params)
    noop = tuple(GoalOp(False, 0.0) for _ in params)
    slots = tuple(Slot(k + 1, tuple(range(k + 2)), (), domains, noop) for k in range(m))
    inst = Instance(
        params,
        slots,
        (PathSpec(tuple(range(m + 2)), ("e",) * (m + 1), tuple(range(m))),),
        tuple(float(h) for h in his),
        tuple(float(h) for h in his),
        (m + 1,),
    )
    even = [tuple(float(a + (k + 1) * d) for a, d in zip(starts, steps, strict=True)) for k in range(m)]
    return inst, even


@settings(max_examples=200, deadline=None)
@given(even_curricula(), st.data())
def test_monotone_even_beats_non_monotone_with_same_endpoints(case, data):
    inst, even = case
    m = len(even)
    if m < 2:
        return
    k = data.draw(st.integers(1, m - 1), label="changed task")
    j = data.draw(st.integers(0, len(inst.params) - 1), label="changed parameter")
    prev = even[k - 1][j]
    nxt = even[k + 1][j] if k + 1 < m else inst.target_initial[j]
    outside = [v for v in range(int(inst.params[j].hi) + 1) if v < prev or v > nxt]
    if not outside:
        return
    v = data.draw(st.sampled_from(outside), label="value")
    other = [list(c) for c in even]
    other[k][j] = float(v)
    other = [tuple(c) for c in other]
    sc = Scorer.of(inst, "smooth")
    assert sc.mean_jump(0, even) < sc.mean_jump(0, other)
    paper = Scorer.of(inst, "paper")
    assert (
        abs(paper.mean_jump(0, even) - paper.mean_jump(0, other)) < 1e-12
    )  # the published score cannot tell


def test_same_endpoints_different_middle_scores_differ():
    params = (ParamSpec("a.x", "int", 0.0, 8.0, 8.0, 8.0),)
    dom = (tuple(float(v) for v in range(9)),)
    noop = (GoalOp(False, 0.0),)
    slots = (Slot(1, (0, 1), (), dom, noop), Slot(2, (0, 1, 2), (), dom, noop))
    inst = Instance(params, slots, (PathSpec((0, 1, 2, 3), ("e",) * 3, (0, 1)),), (8.0,), (8.0,), (3,))
    sc = Scorer.of(inst, "smooth")
    middle = {round(sc.mean_jump(0, ((2.0,), (float(v),))), 12) for v in range(9)}
    assert len(middle) > 1
    assert min(middle) == round(sc.mean_jump(0, ((2.0,), (5.0,))), 12)  # even spacing 2 → 5 → 8 is best
    paper = Scorer.of(inst, "paper")
    assert len({round(paper.mean_jump(0, ((2.0,), (float(v),))), 12) for v in range(9)}) == 1


@settings(max_examples=100, deadline=None)
@given(even_curricula())
def test_smooth_jumps_stay_in_the_unit_interval(case):
    inst, even = case
    for j in Scorer.of(inst, "smooth").candidate_jumps(0, even):
        assert 0.0 <= j <= 1.0
