"""holds: the definitions on hand-checked traces, including the weak/strong and end-of-trace cases."""

from __future__ import annotations

import pytest

from agcl_dsl.ltlf import formula as F
from agcl_dsl.ltlf.semantics import holds

a, b = F.Atom("a"), F.Atom("b")
A, B, AB, E = frozenset({"a"}), frozenset({"b"}), frozenset({"a", "b"}), frozenset()


@pytest.mark.parametrize(
    ("formula", "trace", "expected"),
    [
        (a, [A], True),
        (a, [E, A], False),
        (F.Next(a), [A], False),
        (F.WeakNext(a), [A], True),
        (F.WeakNext(a), [A, E], False),
        (F.Last(), [E], True),
        (F.Last(), [E, E], False),
        (F.Next(F.Last()), [E, E], True),
        (F.Eventually(b), [A, A, B], True),
        (F.Always(a), [A, AB, A], True),
        (F.Always(a), [A, B], False),
        (F.Until(a, b), [A, A, B], True),
        (F.Until(a, b), [A, A, A], False),
        (F.Until(a, b), [B], True),
        (F.WeakUntil(a, b), [A, A, A], True),
        (F.WeakUntil(a, b), [A, E, B], False),
        (F.Release(a, b), [B, B], True),
        (F.Release(a, b), [B, AB, E], True),
        (F.Release(a, b), [B, A], False),
        (F.Iff(a, b), [AB], True),
        (F.Implies(a, b), [E], True),
        (F.Not(F.Next(a)), [A], True),
        (F.Const(False), [E], False),
    ],
)
def test_definitions(formula: F.Formula, trace: list[frozenset[str]], expected: bool) -> None:
    assert holds(formula, trace) is expected


def test_weak_until_inside_larger_formula() -> None:
    # regression: every subformula is evaluated as its own node (no temporaries sharing memo keys)
    c = F.Atom("c")
    f = F.And(F.WeakUntil(b, a), F.WeakUntil(c, b))
    assert holds(f, [A, frozenset({"a", "c"})]) is False
    assert holds(F.WeakUntil(b, a), [A, frozenset({"a", "c"})]) is True


def test_empty_trace_rejected() -> None:
    with pytest.raises(ValueError, match="non-empty"):
        holds(a, [])
