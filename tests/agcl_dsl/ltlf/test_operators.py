"""The operator table agrees with grammars/ltlf.lark: the same operator rules with the same symbols, levels of
the precedence ladder and associativity, and the same reserved words; and the front end reads it."""

from __future__ import annotations

import re

from agcl_dsl.lower import to_formula
from agcl_dsl.ltlf import formula as f
from agcl_dsl.ltlf.operators import (
    ATOM_PRECEDENCE,
    BY_NODE,
    BY_SYMBOL,
    CONSTANTS,
    KEYWORDS,
    OPERATORS,
    UNARY_PRECEDENCE,
)
from agcl_dsl.parser import formula_parser, parse_formula
from agcl_dsl.printer import format_formula
from agcl_dsl.tree_to_ast import FormulaBuilder


def _ladder() -> dict[str, int]:
    """Each rule of the grammar's ladder by its level: `formula`'s chain of pass-through alternatives (a rule
    whose alternative is one other rule) from the loosest; the rule of the atoms comes last."""
    rules = formula_parser().rules
    passes = {
        r.origin.name: r.expansion[0].name
        for r in rules
        if len(r.expansion) == 1 and r.alias is None and not r.expansion[0].is_term
    }
    levels: dict[str, int] = {}
    name = passes["formula"]
    while name in passes:
        levels[name] = len(levels) + 1
        name = passes[name]
    levels[name] = len(levels) + 1
    return levels


def _grammar_operators() -> dict[str, tuple[str, int, str]]:
    """The grammar's operator alternatives: alias → (symbol, level, associativity)."""
    parser = formula_parser()
    patterns = {t.name: t.pattern.value for t in parser.terminals}
    levels = _ladder()
    found = {}
    for r in parser.rules:
        if r.alias is None or not r.alias.endswith("_op"):
            continue
        names = [s.name for s in r.expansion]
        (symbol,) = [patterns[s.name] for s in r.expansion if s.is_term]
        origin = r.origin.name
        if len(names) == 2:
            assert names[1] == origin, r  # `"op" unary`: a prefix operator over its own level
            assoc = "prefix"
        else:
            assoc = "left" if names[0] == origin else "right"
            assert origin in (names[0], names[2]) and names[0] != names[2], r
        found[r.alias] = (symbol, levels[origin], assoc)
    return found


def test_the_grammar_has_the_tables_operators():
    table = {op.rule: (op.symbol, op.precedence, op.associativity) for op in OPERATORS}
    assert _grammar_operators() == table


def test_the_ladders_levels_match():
    levels = _ladder()
    assert max(levels.values()) == ATOM_PRECEDENCE
    assert {op.precedence for op in OPERATORS if op.arity == 1} == {UNARY_PRECEDENCE}


def test_the_grammar_reserves_the_tables_keywords():
    parser = formula_parser()
    (atom,) = [t.pattern.value for t in parser.terminals if t.name == "ATOM"]
    reserved = re.match(r"\(\?!\(\?:([^)]*)\)", atom)
    assert reserved is not None and tuple(reserved.group(1).split("|")) == KEYWORDS
    constants = {r.alias: r.expansion[0].name for r in parser.rules if r.alias and r.alias.endswith("_const")}
    patterns = {t.name: t.pattern.value for t in parser.terminals}
    assert sorted(patterns[t] for t in constants.values()) == sorted(CONSTANTS)


def test_the_table_is_one_to_one():
    assert len(BY_SYMBOL) == len(BY_NODE) == len({op.rule for op in OPERATORS}) == len(OPERATORS)
    for op in OPERATORS:
        assert issubclass(op.node, f.Unary if op.arity == 1 else f.Binary)
    nodes = {c for c in vars(f).values() if isinstance(c, type) and issubclass(c, f.Unary | f.Binary)}
    assert nodes - {f.Unary, f.Binary} == set(BY_NODE)


def test_every_operator_parses_and_prints_back():
    for op in OPERATORS:
        text = f"{op.prefix}a" if op.arity == 1 else f"a {op.symbol} b"
        assert callable(getattr(FormulaBuilder, op.rule))
        node, diagnostics = parse_formula(text)
        assert not diagnostics and node is not None and node.op == op.symbol
        formula = to_formula(node)
        assert type(formula) is op.node and format_formula(formula) == text
