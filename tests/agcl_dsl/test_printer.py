"""The printer: minimal-parenthesis formulas, and canonical documents that reparse to the same tree."""

from pathlib import Path

import pytest

from agcl_dsl.ast import without_spans
from agcl_dsl.cli import main
from agcl_dsl.lower import to_formula
from agcl_dsl.ltlf import formula as f
from agcl_dsl.parser import parse_document, parse_formula, scan_comments
from agcl_dsl.printer import MAX_LINE, format_document, format_formula

a, b, c = f.Atom("a"), f.Atom("b"), f.Atom("c")
EXAMPLES = sorted((Path(__file__).parents[2] / "examples").rglob("*.agcl"))  # every shipped example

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


@pytest.mark.parametrize("path", EXAMPLES + [Path(__file__).parent / "contract.agcl"], ids=lambda p: p.stem)
def test_comments_are_kept_and_formatting_is_idempotent(path):
    text = path.read_text()
    doc, _ = parse_document(text, str(path))
    once = format_document(doc, scan_comments(text))
    again, _ = parse_document(once, "once.agcl")
    assert format_document(again, scan_comments(once)) == once
    assert [c.text for c in scan_comments(once)] == [c.text for c in scan_comments(text)]


COMMENTED = """\
// top
task t "a // not a comment" /* after the header */
oomdp {
  // before the class
  class a { n: int in [0, 1]; }  // after the class
  /* at the end
     of the block */
}
"""


def test_comment_placement():
    doc, diagnostics = parse_document(COMMENTED, "c.agcl")
    assert diagnostics == []
    comments = scan_comments(COMMENTED)
    assert [c.text for c in comments] == [
        "// top",
        "/* after the header */",
        "// before the class",
        "// after the class",
        "/* at the end\n   of the block */",
    ]
    assert (comments[1].span.line, comments[1].span.col) == (2, 29)
    assert (comments[4].span.line, comments[4].span.end_line) == (6, 7)
    once = format_document(doc, comments)
    assert format_document(parse_document(once, "o.agcl")[0], scan_comments(once)) == once
    assert once == (
        "// top\n"
        'task t "a // not a comment"  /* after the header */\n'
        "\n"
        "oomdp {\n"
        "  // before the class\n"
        "  class a { n: int in [0, 1]; }  // after the class\n"
        "  /* at the end\n"
        "     of the block */\n"
        "}\n"
    )


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_every_shipped_example_is_in_canonical_form(path):
    text = path.read_text()
    doc, diagnostics = parse_document(text, str(path))
    assert diagnostics == [] and format_document(doc, scan_comments(text)) == text


def test_fmt_check_passes_on_all_shipped_examples_at_once(capsys):
    assert len(EXAMPLES) > 7  # examples/ and examples/ladder/
    assert main(["fmt", "--check", *map(str, EXAMPLES)]) == 0
    assert capsys.readouterr().err == ""


SIDES = " ".join(f"{side}: real in [10.0, 50.0] cm;" for side in ("length", "width", "height"))
LONG_CLASS = "\n".join(
    ["task t", "oomdp {", f"  class world_size {{ {SIDES} }}", "  class objects { n: int in [1, 3]; }", "}"]
)


def test_a_class_too_long_for_its_line_gets_one_parameter_per_line():
    doc, diagnostics = parse_document(LONG_CLASS, "c.agcl")
    assert diagnostics == []
    text = format_document(doc)
    assert "  class world_size {\n    length: real in [10.0, 50.0] cm;\n    width:" in text
    assert "  class objects { n: int in [1, 3]; }\n" in text  # a short one stays on its line
    assert max(map(len, text.splitlines())) <= MAX_LINE
    again, _ = parse_document(text, "again.agcl")
    assert without_spans(again) == without_spans(doc) and format_document(again) == text


def _chain(names: list[str]) -> f.Formula:
    """!(...) U (n0 & X(!(...) U (n1 & X(... F last))))": an ordered chain that nests one level per event."""
    node: f.Formula = f.Eventually(f.Atom(names[-1]))
    others = f.Or(f.Atom("other"), f.Atom("noise"))
    for name in reversed(names[:-1]):
        node = f.Until(f.Not(others), f.And(f.Atom(name), f.Next(node)))
    return node


@pytest.mark.parametrize("depth", [3, 8, 14])
def test_a_long_nested_objective_breaks_after_its_unary_parentheses(depth):
    formula = _chain([f"event_{k}" for k in range(depth)])
    text = f"task t\nobjective {format_formula(formula)};\n"
    doc, _ = parse_document(text, "t.agcl")
    printed = format_document(doc)
    lines = printed.splitlines()
    assert max(map(len, lines)) <= MAX_LINE
    objective = printed[printed.index("objective") :]
    if len(text.splitlines()[1]) > MAX_LINE:
        assert objective.startswith("objective\n    !(other | noise) U (event_0 & X(\n")
        assert all(line.startswith("    ") for line in objective.splitlines()[1:])
    else:
        assert objective == text.splitlines()[1] + "\n"  # a short one stays on one line
    again, diagnostics = parse_document(printed, "again.agcl")
    assert diagnostics == [] and without_spans(again) == without_spans(doc)
    assert format_document(again) == printed
