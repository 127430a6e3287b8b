"""Similarity (eq. 2–3, the rule for target value 0) and the jump-score registry."""

from __future__ import annotations

from pathlib import Path

import pytest

from solver.instance import GoalOp, Instance, ParamSpec, PathSpec, Slot
from solver.similarity import JUMPS, Scorer, jump_score, param_score, score_extent, sim


def _p(lo: float, hi: float, target: float, goal: float | None = None) -> ParamSpec:
    return ParamSpec("a.x", "int", lo, hi, target, target if goal is None else goal)


def test_ratio_rule_for_nonzero_target():
    assert param_score(3.0, _p(0.0, 4.0, 4.0)) == 0.75
    assert param_score(12.0, _p(6.0, 12.0, 12.0)) == 1.0
    assert param_score(1.0, _p(0.0, 4.0, 4.0, 2.0), goal=True) == 0.5  # against the target's goal value


def test_zero_target_rule_is_one_minus_distance_over_range():
    assert param_score(0.0, _p(0.0, 4.0, 0.0)) == 1.0
    assert param_score(1.0, _p(0.0, 4.0, 0.0)) == 0.75
    assert param_score(4.0, _p(0.0, 4.0, 0.0)) == 0.0
    assert param_score(3.0, _p(3.0, 3.0, 0.0)) == 1.0  # a degenerate range


def test_sim_of_the_target_is_one_and_distractors_count():
    params = (
        ParamSpec("a.x", "int", 0, 4, 4.0, 2.0),
        ParamSpec("gems.env", "int", 0, 2, 0.0, 0.0),  # a distractor with target 0
    )
    assert sim((4.0, 0.0), params, False) == 1.0
    assert sim((2.0, 0.0), params, False) == pytest.approx(0.75)
    assert sim((2.0, 2.0), params, False) == pytest.approx(0.25)


def test_score_extent_uses_range_and_target():
    assert score_extent(ParamSpec("a.x", "int", 6, 12, 12.0, 12.0), False) == pytest.approx(0.5)
    assert score_extent(ParamSpec("a.x", "int", 0, 0, 0.0, 0.0), False) == 1.0  # cannot move: normaliser 1


def _instance() -> Instance:
    params = (ParamSpec("a.x", "int", 0, 4, 4.0, 4.0), ParamSpec("b.y", "int", 0, 2, 2.0, 1.0))
    slots = tuple(
        Slot(n, (0, n), (), (tuple(float(v) for v in range(5)), (0.0, 1.0, 2.0)), (GoalOp(False, 0.0),) * 2)
        for n in (1, 2)
    )
    return Instance(
        params, slots, (PathSpec((0, 1, 2, 3), ("e", "e", "e"), (0, 1)),), (4.0, 2.0), (4.0, 1.0), (3,)
    )


def test_paper_jump_is_eq_1_and_telescopes():
    inst = _instance()
    sc = Scorer.of(inst, "paper")
    a, b = sc.scores(0, (1.0, 0.0)), sc.scores(1, (3.0, 2.0))
    ta, ga = sc.point(0, (1.0, 0.0))
    tb, gb = sc.point(1, (3.0, 2.0))
    assert sc.jump_between(a, b) == pytest.approx(0.5 * (tb - ta + gb - ga))
    # every choice of the middle task gives the same sum
    sums = {round(sum(sc.candidate_jumps(0, ((1.0, 0.0), (m, n)))), 12) for m in range(5) for n in range(3)}
    assert len(sums) == 1


def test_smooth_jump_stays_in_unit_interval_and_charges_the_origin():
    inst = _instance()
    sc = Scorer.of(inst, "smooth")
    for x in range(5):
        for y in range(3):
            for u in range(5):
                j = sc.jump_between(sc.scores(0, (float(x), float(y))), sc.scores(1, (float(u), 0.0)))
                assert 0.0 <= j <= 1.0
    assert sc.origin(0) == sc.scores(0, (0.0, 0.0))
    assert len(sc.candidate_jumps(0, ((0.0, 0.0), (1.0, 1.0)))) == 2 + 1


def test_registry_and_unknown_name():
    assert set(JUMPS) >= {"paper", "smooth"}
    with pytest.raises(KeyError, match="unknown jump score"):
        jump_score("nope")


def test_smooth_pieces_are_convex_and_exact_at_breakpoints():
    js = JUMPS["smooth"]
    for k in range(9):
        assert js.component(k / 8) == pytest.approx((k / 8) ** 2)
    assert js.component(-0.25) == pytest.approx(0.25)
    slopes = sorted(a for a, _ in js.pieces)
    assert slopes == sorted(set(slopes))


def test_score_extent_covers_a_target_outside_a_noisy_range():
    p = ParamSpec("trees.env", "int", 0.0, 3.0, 4.0, 4.0)
    assert score_extent(p, False) == pytest.approx(1.0)  # from 0/4 up to the target's 4/4


def test_smooth_jumps_to_the_target_stay_in_unit_interval_with_noisy_ranges():

    from agcl_dsl.frontend import load_model
    from agcl_dsl.ltlf.construct import to_dfa
    from solver.tasks import build_instance

    model = load_model(Path(__file__).resolve().parents[2] / "examples" / "pogo_noisy.agcl")
    inst = build_instance(model, to_dfa(model.objective))
    sc = Scorer.of(inst, "smooth")
    target = sc.scores(None, ())
    for i, s in enumerate(inst.slots):
        for config in (s.minimal(), tuple(d[-1] for d in s.domains)):
            assert 0.0 <= sc.jump_between(sc.scores(i, config), target) <= 1.0
            assert 0.0 <= sc.jump_between(target, sc.scores(i, config)) <= 1.0
