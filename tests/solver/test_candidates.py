"""solver.candidates: the running argmin's tie-break and the keys of a candidate's tasks."""

from __future__ import annotations

from solver.candidates import TIE_TOL, Lowest


def test_the_first_of_equal_scores_wins_and_the_tie_is_recorded():
    low: Lowest[str] = Lowest()
    low.offer(2.0, "a")
    low.offer(1.0, "b")
    assert (low.item, low.score, low.tie) == ("b", 1.0, False)
    low.offer(1.0 + TIE_TOL / 2, "c")
    assert (low.item, low.tie) == ("b", True)
    low.offer(1.0 - 2 * TIE_TOL, "d")
    assert low.item == "d"
