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
class Not(Formula):
    arg: Formula


@dataclass(frozen=True, slots=True)
class And(Formula):
    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Or(Formula):
    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Implies(Formula):
    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Iff(Formula):
    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Next(Formula):
    """Strong next `X`."""

    arg: Formula


@dataclass(frozen=True, slots=True)
class WeakNext(Formula):
    """Weak next `WX`."""

    arg: Formula


@dataclass(frozen=True, slots=True)
class Eventually(Formula):
    arg: Formula


@dataclass(frozen=True, slots=True)
class Always(Formula):
    arg: Formula


@dataclass(frozen=True, slots=True)
class Until(Formula):
    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class WeakUntil(Formula):
    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Release(Formula):
    left: Formula
    right: Formula


def atoms(f: Formula) -> frozenset[str]:
    """The atomic propositions that occur in `f`."""
    if isinstance(f, Atom):
        return frozenset((f.name,))
    out: frozenset[str] = frozenset()
    for name in getattr(f, "__slots__", ()):
        child = getattr(f, name)
        if isinstance(child, Formula):
            out |= atoms(child)
    return out
