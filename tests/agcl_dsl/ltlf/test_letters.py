"""possible_letters: order and counts."""

from __future__ import annotations

import pytest

from agcl_dsl.ltlf.letters import possible_letters


def test_one_event_per_step() -> None:
    assert possible_letters(("t", "r", "p"), 1) == (
        frozenset(),
        frozenset({"t"}),
        frozenset({"r"}),
        frozenset({"p"}),
    )


def test_all_subsets_in_size_order() -> None:
    letters = possible_letters(("a", "b", "c"), None)
    assert len(letters) == 8 == len(set(letters))
    assert [len(x) for x in letters] == [0, 1, 1, 1, 2, 2, 2, 3]
    assert letters[4] == frozenset({"a", "b"})


def test_bounded_events() -> None:
    assert len(possible_letters(("a", "b", "c", "d"), 2)) == 1 + 4 + 6
    assert possible_letters((), None) == (frozenset(),)


def test_negative_bound_rejected() -> None:
    with pytest.raises(ValueError, match="events_per_step"):
        possible_letters(("a",), -1)
