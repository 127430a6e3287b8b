"""Emptiness, universality, restriction, transition tables and equivalence."""

from __future__ import annotations

import pytest

from agcl_dsl.ltlf import families
from agcl_dsl.ltlf import formula as F
from agcl_dsl.ltlf.analysis import (
    equivalent,
    is_empty,
    is_universal,
    letter_table,
    restrict,
    transition_table,
)
from agcl_dsl.ltlf.construct import to_dfa
from agcl_dsl.ltlf.dfa import DFA, Edge
from agcl_dsl.ltlf.letters import possible_letters

a, b = F.Atom("a"), F.Atom("b")


def test_empty_and_universal() -> None:
    unsat = to_dfa(F.And(F.Eventually(a), F.Always(F.Not(a))))
    valid = to_dfa(F.Or(F.Eventually(a), F.Always(F.Not(a))))
    plain = to_dfa(F.Eventually(a))
    assert is_empty(unsat) and not is_universal(unsat)
    assert is_universal(valid) and not is_empty(valid)
    assert not is_empty(plain) and not is_universal(plain)


def test_emptiness_depends_on_letters() -> None:
    both = to_dfa(F.Eventually(F.And(a, b)))
    assert not is_empty(both)
    assert is_empty(both, possible_letters(both.atoms, 1))
    assert is_universal(to_dfa(F.Always(F.Not(F.And(a, b)))), possible_letters(("a", "b"), 1))


def test_restrict_changes_only_accepting() -> None:
    dfa = to_dfa(families.pogo_stick())
    other = restrict(dfa, frozenset({1}))
    assert other.accepting == frozenset({1}) and other.edges == dfa.edges
    with pytest.raises(ValueError, match="not states"):
        restrict(dfa, frozenset({99}))


def test_transition_table_matches_step() -> None:
    dfa = to_dfa(families.pogo_stick())
    letters = possible_letters(dfa.atoms, None)
    table = transition_table(dfa, letters)
    assert len(table) == dfa.num_states
    for s, row in enumerate(table):
        assert row == tuple(dfa.step(s, x) for x in letters)


def test_equivalence() -> None:
    x = to_dfa(F.Not(F.Until(a, b)))
    y = to_dfa(F.Release(F.Not(a), F.Not(b)))
    z = to_dfa(F.WeakUntil(a, b))
    assert equivalent(x, y)
    assert not equivalent(x, z)
    # over single-event letters, F(a & b) is the same as false
    assert equivalent(
        to_dfa(F.Eventually(F.And(a, b))),
        to_dfa(F.And(F.Const(False), F.Or(a, b))),
        possible_letters(("a", "b"), 1),
    )
    assert not equivalent(to_dfa(F.Eventually(F.And(a, b))), to_dfa(F.And(F.Const(False), F.Or(a, b))))


def test_letter_table_refuses_overlapping_or_missing_guards() -> None:
    a_true, a_false = ((("a", True),),), ((("a", False),),)
    fine = DFA(("a",), 2, 0, frozenset({1}), (Edge(0, 1, a_true), Edge(0, 0, a_false), Edge(1, 1, ((),))))
    assert letter_table(fine).tolist() == [[0, 1], [1, 1]]
    overlapping = DFA(
        ("a",), 2, 0, frozenset({1}), (Edge(0, 1, ((),)), Edge(0, 0, a_false), Edge(1, 1, ((),)))
    )
    missing = DFA(("a",), 2, 0, frozenset({1}), (Edge(0, 1, a_true), Edge(1, 1, ((),))))
    for bad in (overlapping, missing):
        with pytest.raises(ValueError, match="overlap or do not cover"):
            letter_table(bad)
