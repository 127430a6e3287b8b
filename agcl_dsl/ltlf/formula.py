"""Span-free LTLf formulas: the form the checked model, the DFA compiler and the evaluator share.

Semantics are over finite, non-empty traces (see docs/language.md): `X φ` is strong next (there is a next
instant and φ holds there), `WX φ` is weak next (no next instant, or φ holds there), `last` holds exactly at
the final instant. `U` is strong until, `W` weak until, `R` release (φ R ψ ≡ ¬(¬φ U ¬ψ)).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Formula:
    """Base class of every LTLf formula node."""


@dataclass(frozen=True, slots=True)
class Atom(Formula):
    name: str


@dataclass(frozen=True, slots=True)
class Const(Formula):
    """`true` or `false`."""

    value: bool


@dataclass(frozen=True, slots=True)
class Last(Formula):
    """Holds at the final instant of the trace."""


@dataclass(frozen=True, slots=True)
class Unary(Formula):
    """Base class of the prefix operators: one operand."""

    arg: Formula


@dataclass(frozen=True, slots=True)
class Binary(Formula):
    """Base class of the binary operators: two operands."""

    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Not(Unary):
    """`!φ`."""


@dataclass(frozen=True, slots=True)
class And(Binary):
    """`φ & ψ`."""


@dataclass(frozen=True, slots=True)
class Or(Binary):
    """`φ | ψ`."""


@dataclass(frozen=True, slots=True)
class Implies(Binary):
    """`φ -> ψ`."""


@dataclass(frozen=True, slots=True)
class Iff(Binary):
    """`φ <-> ψ`."""


@dataclass(frozen=True, slots=True)
class Next(Unary):
    """`X φ`: strong next."""


@dataclass(frozen=True, slots=True)
class WeakNext(Unary):
    """`WX φ`: weak next."""


@dataclass(frozen=True, slots=True)
class Eventually(Unary):
    """`F φ`: φ holds at some instant from now on."""


@dataclass(frozen=True, slots=True)
class Always(Unary):
    """`G φ`: φ holds at every instant from now on."""


@dataclass(frozen=True, slots=True)
class Until(Binary):
    """`φ U ψ`: strong until, ψ holds at some instant and φ at every instant before it."""


@dataclass(frozen=True, slots=True)
class WeakUntil(Binary):
    """`φ W ψ`: weak until, φ U ψ or G φ."""


@dataclass(frozen=True, slots=True)
class Release(Binary):
    """`φ R ψ`: release, ¬(¬φ U ¬ψ)."""


def atoms(f: Formula) -> frozenset[str]:
    """The atomic propositions that occur in `f`."""
    if isinstance(f, Atom):
        return frozenset((f.name,))
    if isinstance(f, Unary):
        return atoms(f.arg)
    if isinstance(f, Binary):
        return atoms(f.left) | atoms(f.right)
    return frozenset()
