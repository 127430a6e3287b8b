"""The printer: minimal-parenthesis formulas, and canonical documents that reparse to the same tree."""

from pathlib import Path

import pytest

from agcl_dsl.ast import without_spans
from agcl_dsl.checks.lower import to_formula
from agcl_dsl.ltlf import formula as f
from agcl_dsl.parser import parse_document, parse_formula
from agcl_dsl.printer import format_document, format_formula

a, b, c = f.Atom("a"), f.Atom("b"), f.Atom("c")
EXAMPLES = sorted((Path(__file__).parents[2] / "examples").glob("*.agcl"))

FORMULAS = [
    (f.And(f.Or(a, b), c), "(a | b) & c"),
    (f.Or(a, f.And(b, c)), "a | b & c"),
    (f.And(f.And(a, b), c), "a & b & c"),
    (f.And(a, f.And(b, c)), "a & (b & c)"),
    (f.Implies(f.Implies(a, b), c), "(a -> b) -> c"),
    (f.Implies(a, f.Implies(b, c)), "a -> b -> c"),
    (f.Until(f.Until(a, b), c), "(a U b) U c"),
    (f.Until(a, f.Release(b, c)), "a U b R c"),
    (f.And(a, f.Until(b, c)), "a & b U c"),
    (f.Until(f.And(a, b), c), "(a & b) U c"),
    (f.Not(f.Not(a)), "!!a"),
    (f.Eventually(f.Not(a)), "F !a"),
    (f.Not(f.Eventually(a)), "!F a"),
    (f.Next(f.Until(a, b)), "X(a U b)"),
    (f.WeakNext(f.Last()), "WX last"),
    (f.Iff(f.Const(True), f.Const(False)), "true <-> false"),
    (f.Until(f.Eventually(a), b), "F a U b"),
]


@pytest.mark.parametrize(("formula", "text"), FORMULAS, ids=[t for _, t in FORMULAS])
def test_format_formula(formula, text):
    assert format_formula(formula) == text
    node, diagnostics = parse_formula(text)
    assert diagnostics == [] and to_formula(node) == formula


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_canonical_text_reparses_to_the_same_tree_and_is_stable(path):
    doc, _ = parse_document(path.read_text(), str(path))
    canonical = format_document(doc)
    again, diagnostics = parse_document(canonical, "canonical.agcl")
    assert diagnostics == []
    assert without_spans(again) == without_spans(doc)
    assert format_document(again) == canonical


def test_long_objectives_break_at_top_level_conjunctions():
    doc, _ = parse_document((Path(__file__).parent / "contract.agcl").read_text(), "c.agcl")
    text = format_document(doc)
    assert "objective\n    G((tree -> !rock & !pogo)" in text
    assert "\n  & !pogo U rock\n  & F pogo;\n" in text
