"""Language equivalence with the independent oracle ltlf2dfa + MONA, on non-empty traces (product check)."""

from __future__ import annotations

import random
import shutil

import pytest

from agcl_dsl.ltlf import families
from agcl_dsl.ltlf import formula as F
from agcl_dsl.ltlf.analysis import equivalent, equivalent_by_tables
from agcl_dsl.ltlf.construct import to_dfa
from agcl_dsl.ltlf.mona import ltlf2dfa_syntax, mona_dfa

pytestmark = [
    pytest.mark.oracle,
    pytest.mark.skipif(shutil.which("mona") is None, reason="MONA is not installed"),
]
pytest.importorskip("ltlf2dfa")

FAMILY_CASES = [
    ("F tree & F rock", F.And(F.Eventually(F.Atom("tree")), F.Eventually(F.Atom("rock"))), 4),
    ("pogo-stick", families.pogo_stick(), 8),
    ("F p1..F p6", families.eventualities(6), 64),
    ("sequence 8", families.sequence(8), 9),
    ("nested until 8", families.nested_until(8), 10),
    ("G(a -> X^4 b)", families.response(4), 17),
]


@pytest.mark.parametrize(("name", "formula", "states"), FAMILY_CASES, ids=[c[0] for c in FAMILY_CASES])
def test_families_match_oracle(name: str, formula: F.Formula, states: int) -> None:
    ours, oracle = to_dfa(formula), mona_dfa(formula)
    assert ours.num_states == oracle.num_states == states
    assert equivalent(ours, oracle)


LARGE_CASES = [
    ("F p1..F p10", families.eventualities(10), 1024),
    ("sequence 12", families.sequence(12), 13),
    ("nested until 32", families.nested_until(32), 34),
    ("G(a -> X^8 b)", families.response(8), 257),
]


@pytest.mark.parametrize(("name", "formula", "states"), LARGE_CASES, ids=[c[0] for c in LARGE_CASES])
def test_larger_family_members_match_oracle_on_explicit_tables(
    name: str, formula: F.Formula, states: int
) -> None:
    ours, oracle = to_dfa(formula), mona_dfa(formula)
    assert ours.num_states == oracle.num_states == states
    assert equivalent_by_tables(ours, oracle)


@pytest.mark.parametrize("seed", range(16))
def test_random_formulas_match_oracle(seed: int) -> None:
    rng = random.Random(seed)
    for _ in range(10):
        atoms = ("a", "b", "c", "d")[: rng.randint(2, 4)]
        f = families.random_formula(rng, atoms, rng.randint(1, 8))
        ours, oracle = to_dfa(f, atoms), mona_dfa(f, atoms)
        assert equivalent(ours, oracle), f
        # the oracle also fixes the empty trace's acceptance, which can cost it one state, never more
        assert ours.num_states <= oracle.num_states <= ours.num_states + 1, f


def test_oracle_distinguishes_different_languages() -> None:
    a, b = F.Atom("a"), F.Atom("b")
    assert not equivalent(to_dfa(F.Until(a, b)), mona_dfa(F.WeakUntil(a, b)))
    assert not equivalent(to_dfa(F.Next(a)), mona_dfa(F.WeakNext(a)))


def test_syntax_is_fully_parenthesised() -> None:
    a, b, c = F.Atom("a"), F.Atom("b"), F.Atom("c")
    names = {"a": "a0", "b": "a1", "c": "a2"}
    assert ltlf2dfa_syntax(F.Until(F.And(a, b), c), names) == "((((a0) & (a1))) U (a2))"
    assert ltlf2dfa_syntax(F.WeakUntil(a, b), names) == "(((a0) U (a1)) | G(a0))"
