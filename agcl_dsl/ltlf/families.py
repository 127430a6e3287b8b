"""Named LTLf formula families used as benchmarks and regression cases, and a seeded random formula
generator.

The families are the ones docs/benchmarks/ltlf.md measures: the pogo-stick objective of the gridworld,
the conjunction of k eventualities (2^k states), nested sequences, nested untils and the k-step response
`G(a -> X^k b)`. `random_formula` draws a formula over given atoms from a `random.Random`, covering every
operator.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from functools import reduce

from agcl_dsl.ltlf import formula as F


def conjunction(parts: Sequence[F.Formula]) -> F.Formula:
    return reduce(F.And, parts)


def pogo_stick() -> F.Formula:
    """G(t, r, p mutually exclusive) & (!p U (t & X(!p U t))) & (!p U r) & F p: 2 trees, a rock, craft."""
    t, r, p = F.Atom("tree"), F.Atom("rock"), F.Atom("pogo")

    def only(x: F.Formula, *others: F.Formula) -> F.Formula:
        return F.Implies(x, conjunction([F.Not(o) for o in others]))

    exclusive = F.Always(conjunction([only(t, r, p), only(r, t, p), only(p, r, t)]))
    two_trees = F.Until(F.Not(p), F.And(t, F.Next(F.Until(F.Not(p), t))))
    return conjunction([exclusive, two_trees, F.Until(F.Not(p), r), F.Eventually(p)])


def props(n: int) -> list[F.Atom]:
    return [F.Atom(f"p{i}") for i in range(1, n + 1)]


def eventualities(k: int) -> F.Formula:
    """F p1 & … & F pk."""
    return conjunction([F.Eventually(a) for a in props(k)])


def sequence(n: int) -> F.Formula:
    """F(p1 & X F(p2 & … X F pn)): the propositions in order."""
    atoms = props(n)
    out: F.Formula = F.Eventually(atoms[-1])
    for a in reversed(atoms[:-1]):
        out = F.Eventually(F.And(a, F.Next(out)))
    return out


def nested_until(n: int) -> F.Formula:
    """e1 = a U b, en = a U (b & X e(n-1))."""
    a, b = F.Atom("a"), F.Atom("b")
    out: F.Formula = F.Until(a, b)
    for _ in range(n - 1):
        out = F.Until(a, F.And(b, F.Next(out)))
    return out


def response(k: int) -> F.Formula:
    """G(a -> X^k b)."""
    target: F.Formula = F.Atom("b")
    for _ in range(k):
        target = F.Next(target)
    return F.Always(F.Implies(F.Atom("a"), target))


_UNARY = (F.Not, F.Next, F.WeakNext, F.Eventually, F.Always)
_BINARY = (F.And, F.Or, F.Implies, F.Iff, F.Until, F.WeakUntil, F.Release)


def random_formula(rng: random.Random, atoms: Sequence[str], size: int) -> F.Formula:
    """A random formula with about `size` operators over `atoms` (all operators, constants and `last`)."""
    if size <= 0:
        roll = rng.random()
        if roll < 0.08:
            return F.Const(rng.random() < 0.5)
        if roll < 0.14:
            return F.Last()
        return F.Atom(rng.choice(list(atoms)))
    if rng.random() < 0.4:
        return rng.choice(_UNARY)(random_formula(rng, atoms, size - 1))
    left = rng.randint(0, size - 1)
    op = rng.choice(_BINARY)
    return op(random_formula(rng, atoms, left), random_formula(rng, atoms, size - 1 - left))
