"""The LTLf operator table: every operator's symbol, formula node, place on the precedence ladder and grammar
rule, in one place.

The grammar (grammars/ltlf.lark) is text and states the same ladder; tests/agcl_dsl/ltlf/test_operators.py
checks that its operator rules, their symbols, levels and associativity, and its reserved words agree with
this table. The tree-to-AST step, lowering, the printer and the name checks read the table.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from agcl_dsl.ltlf import formula as f

Associativity = Literal["left", "right", "prefix"]


@dataclass(frozen=True, slots=True)
class Operator:
    symbol: str  # as written and printed: `!`, `X`, `<->`, ...
    node: type[f.Unary] | type[f.Binary]  # its span-free formula class
    precedence: int  # its level of the ladder: 1 binds loosest, `ATOM_PRECEDENCE` tightest
    associativity: Associativity  # `prefix` for the unary operators
    rule: str  # the alias of its alternative in ltlf.lark, and the tree-to-AST method of that name

    @property
    def arity(self) -> int:
        return 1 if self.associativity == "prefix" else 2

    @property
    def prefix(self) -> str:
        """A unary operator as printed before its operand: a word operator is followed by a space (`X a`; `Xa`
        would be an atom), `!` is not (`!a`)."""
        return f"{self.symbol} " if self.symbol.isalpha() else self.symbol


UNARY_PRECEDENCE = 6  # every prefix operator's level
ATOM_PRECEDENCE = 7  # atoms, constants and parenthesised formulas

# Unary operators first, then the binary ones from the loosest; the word operators' order is the order in
# which the reserved words are listed (`KEYWORDS`).
OPERATORS: tuple[Operator, ...] = (
    Operator("!", f.Not, UNARY_PRECEDENCE, "prefix", "not_op"),
    Operator("X", f.Next, UNARY_PRECEDENCE, "prefix", "next_op"),
    Operator("WX", f.WeakNext, UNARY_PRECEDENCE, "prefix", "weak_next_op"),
    Operator("F", f.Eventually, UNARY_PRECEDENCE, "prefix", "eventually_op"),
    Operator("G", f.Always, UNARY_PRECEDENCE, "prefix", "always_op"),
    Operator("<->", f.Iff, 1, "left", "iff_op"),
    Operator("->", f.Implies, 2, "right", "implies_op"),
    Operator("|", f.Or, 3, "left", "or_op"),
    Operator("&", f.And, 4, "left", "and_op"),
    Operator("U", f.Until, 5, "right", "until_op"),
    Operator("R", f.Release, 5, "right", "release_op"),
    Operator("W", f.WeakUntil, 5, "right", "weak_until_op"),
)
BY_SYMBOL: dict[str, Operator] = {op.symbol: op for op in OPERATORS}
BY_NODE: dict[type, Operator] = {op.node: op for op in OPERATORS}

CONSTANTS: tuple[str, ...] = ("true", "false", "last")
# The words a formula reserves: they cannot be atom names (nor name propositions).
KEYWORDS: tuple[str, ...] = (*(op.symbol for op in OPERATORS if op.symbol.isalpha()), *CONSTANTS)
