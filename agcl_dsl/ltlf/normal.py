"""Interned negation normal form of LTLf formulas, and the obligation DNF used as DFA states.

Every formula is rewritten into negation normal form over literals, `true`/`false`, n-ary `and`/`or`,
strong and weak next (`X`, `WX`), until (`U`) and release (`R`), and interned: structurally equal
subformulas get one integer id, so later stages hash and compare small integers instead of formula trees.
Derived operators are expanded: `F φ = true U φ`, `G φ = false R φ`, `φ W ψ = ψ R (φ | ψ)`, `last = WX
false`, `¬X φ = WX ¬φ`.

An *obligation term* is a frozenset of formula ids that must all hold at the next instant; the reserved
id `NEXT_EXISTS` in a term means "a next instant must exist" (it comes from a strong `X`). A *state DNF*
is a minimal antichain of terms (no term is a superset of another): the disjunction of its terms.
"""

from __future__ import annotations

from collections.abc import Iterable

from agcl_dsl.ltlf import formula as F

Term = frozenset[int]
Dnf = frozenset[Term]

NEXT_EXISTS = 0
TRUE_ID = 1
FALSE_ID = 2


def minimal_terms(terms: Iterable[Term]) -> Dnf:
    """The canonical antichain of `terms`: drop every term that is a superset of another (it implies it).

    A term holding `FALSE_ID` is met only by the trace ending now: with `NEXT_EXISTS` it is dropped, without
    it every other (weak) obligation is vacuous, so it becomes `{FALSE_ID}`.
    """
    unique = {_normal_term(t) for t in terms}
    unique.discard(_UNSAT)
    if len(unique) <= 1:
        return frozenset(unique)
    return _antichain(unique)


def _antichain(unique: set[Term]) -> Dnf:
    """Drop supersets; a term can only contain a strictly shorter one, so only those are compared."""
    kept: list[Term] = []
    shorter = 0
    size = -1
    for term in sorted(unique, key=len):
        if len(term) != size:
            size = len(term)
            shorter = len(kept)
        if not any(k <= term for k in kept[:shorter]):
            kept.append(term)
    return frozenset(kept)


_UNSAT: Term = frozenset((NEXT_EXISTS, FALSE_ID))
_ONLY_FALSE: Term = frozenset((FALSE_ID,))


def _normal_term(t: Term) -> Term:
    if FALSE_ID not in t:
        return t
    return _UNSAT if NEXT_EXISTS in t else _ONLY_FALSE


def dnf_or(a: Dnf, b: Dnf) -> Dnf:
    """The disjunction of two antichains (already normal, so only cross pairs can contain one another)."""
    if len(a) > len(b):
        a, b = b, a
    if len(a) == 1:
        (ta,) = a
        if ta in b:
            return b
        if not any(tb <= ta for tb in b):
            return frozenset(tb for tb in b if not ta <= tb) | a
        return b
    return _antichain(set(a | b))


def dnf_and(a: Dnf, b: Dnf) -> Dnf:
    if len(a) == 1 and len(b) == 1:
        (ta,) = a
        (tb,) = b
        return minimal_terms((ta | tb,))
    return minimal_terms(ta | tb for ta in a for tb in b)


class FormulaTable:
    """Hash-consed NNF formula nodes. `node(i)` is a tuple whose first item names the operator."""

    def __init__(self) -> None:
        self._nodes: list[tuple] = [("next-exists",), ("true",), ("false",)]
        self._ids: dict[tuple, int] = {n: i for i, n in enumerate(self._nodes)}
        self._dnf: dict[int, Dnf] = {}
        self._converted: dict[tuple[int, bool], tuple[F.Formula, int]] = {}  # by object identity

    def node(self, i: int) -> tuple:
        return self._nodes[i]

    def _intern(self, key: tuple) -> int:
        found = self._ids.get(key)
        if found is None:
            found = len(self._nodes)
            self._nodes.append(key)
            self._ids[key] = found
        return found

    def literal(self, atom: str, positive: bool) -> int:
        return self._intern(("lit", atom, positive))

    def junction(self, op: str, args: Iterable[int]) -> int:
        """n-ary `and`/`or`: flattened, deduplicated, sorted; constants and complementary literals folded."""
        unit, zero = (TRUE_ID, FALSE_ID) if op == "and" else (FALSE_ID, TRUE_ID)
        flat: set[int] = set()
        for a in args:
            node = self._nodes[a]
            if node[0] == op:
                flat.update(node[1])
            elif a == zero:
                return zero
            elif a != unit:
                flat.add(a)
        for a in flat:
            node = self._nodes[a]
            if node[0] == "lit" and self._ids.get(("lit", node[1], not node[2])) in flat:
                return zero
        if not flat:
            return unit
        if len(flat) == 1:
            return next(iter(flat))
        return self._intern((op, tuple(sorted(flat))))

    def unary(self, op: str, arg: int) -> int:
        return self._intern((op, arg))

    def binary(self, op: str, left: int, right: int) -> int:
        return self._intern((op, left, right))

    def from_formula(self, f: F.Formula, negate: bool = False) -> int:
        """The NNF id of `f` (of `¬f` when `negate`). Each subformula object is converted once per polarity
        (`a <-> b` reads both operands twice, so nested `<->` would otherwise take exponential time)."""
        key = (id(f), negate)
        found = self._converted.get(key)
        if found is not None and found[0] is f:
            return found[1]
        out = self._convert(f, negate)
        self._converted[key] = (f, out)  # the reference keeps `f` alive, so its id is not reused
        return out

    def _convert(self, f: F.Formula, negate: bool) -> int:
        conv = self.from_formula
        match f:
            case F.Atom(name):
                return self.literal(name, not negate)
            case F.Const(value):
                return TRUE_ID if value != negate else FALSE_ID
            case F.Last():
                return self.unary("X", TRUE_ID) if negate else self.unary("WX", FALSE_ID)
            case F.Not(arg):
                return conv(arg, not negate)
            case F.And(left, right) | F.Or(left, right):
                is_and = isinstance(f, F.And) != negate
                return self.junction("and" if is_and else "or", (conv(left, negate), conv(right, negate)))
            case F.Implies(left, right):
                return conv(F.Or(F.Not(left), right), negate)
            case F.Iff(left, right):
                pos = self.junction("and", (conv(left), conv(right)))
                neg = self.junction("and", (conv(left, True), conv(right, True)))
                if not negate:
                    return self.junction("or", (pos, neg))
                mixed_a = self.junction("and", (conv(left), conv(right, True)))
                mixed_b = self.junction("and", (conv(left, True), conv(right)))
                return self.junction("or", (mixed_a, mixed_b))
            case F.Next(arg):
                return self.unary("WX" if negate else "X", conv(arg, negate))
            case F.WeakNext(arg):
                return self.unary("X" if negate else "WX", conv(arg, negate))
            case F.Eventually(arg):
                if negate:
                    return self.binary("R", FALSE_ID, conv(arg, True))
                return self.binary("U", TRUE_ID, conv(arg))
            case F.Always(arg):
                if negate:
                    return self.binary("U", TRUE_ID, conv(arg, True))
                return self.binary("R", FALSE_ID, conv(arg))
            case F.Until(left, right):
                if negate:
                    return self.binary("R", conv(left, True), conv(right, True))
                return self.binary("U", conv(left), conv(right))
            case F.Release(left, right):
                if negate:
                    return self.binary("U", conv(left, True), conv(right, True))
                return self.binary("R", conv(left), conv(right))
            case F.WeakUntil(left, right):
                if negate:
                    both_false = self.junction("and", (conv(left, True), conv(right, True)))
                    return self.binary("U", conv(right, True), both_false)
                return self.binary("R", conv(right), self.junction("or", (conv(left), conv(right))))
        raise TypeError(f"not an LTLf formula node: {f!r}")

    def dnf(self, i: int) -> Dnf:
        """The obligation DNF of formula `i`: `and`/`or` distributed, every other node one obligation."""
        found = self._dnf.get(i)
        if found is not None:
            return found
        node = self._nodes[i]
        if i == TRUE_ID:
            out: Dnf = frozenset((frozenset(),))
        elif i == FALSE_ID:
            out = frozenset((_ONLY_FALSE,))
        elif node[0] == "or":
            out = frozenset()
            for a in node[1]:
                out = dnf_or(out, self.dnf(a))
        elif node[0] == "and":
            out = frozenset((frozenset(),))
            for a in node[1]:
                out = dnf_and(out, self.dnf(a))
        else:
            out = frozenset((frozenset((i,)),))
        self._dnf[i] = out
        return out
