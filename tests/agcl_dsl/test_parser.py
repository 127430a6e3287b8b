"""The grammars: LTLf precedence and associativity, positions, and syntax errors in plain words."""

import pytest

from agcl_dsl.lower import to_formula
from agcl_dsl.ltlf import formula as f
from agcl_dsl.parser import parse_document, parse_formula

a, b, c = f.Atom("a"), f.Atom("b"), f.Atom("c")

PRECEDENCE = [
    ("a <-> b <-> c", f.Iff(f.Iff(a, b), c)),
    ("a -> b -> c", f.Implies(a, f.Implies(b, c))),
    ("a <-> b -> c", f.Iff(a, f.Implies(b, c))),
    ("a -> b | c", f.Implies(a, f.Or(b, c))),
    ("a | b & c", f.Or(a, f.And(b, c))),
    ("a & b | c", f.Or(f.And(a, b), c)),
    ("a | b | c", f.Or(f.Or(a, b), c)),
    ("a & b U c", f.And(a, f.Until(b, c))),
    ("a U b R c", f.Until(a, f.Release(b, c))),
    ("a W b U c", f.WeakUntil(a, f.Until(b, c))),
    ("(a U b) R c", f.Release(f.Until(a, b), c)),
    ("F a U b", f.Until(f.Eventually(a), b)),
    ("!a & b", f.And(f.Not(a), b)),
    ("!(a & b)", f.Not(f.And(a, b))),
    ("X WX a", f.Next(f.WeakNext(a))),
    ("G F !a", f.Always(f.Eventually(f.Not(a)))),
    ("F a & G b", f.And(f.Eventually(a), f.Always(b))),
    ("true & !false | last", f.Or(f.And(f.Const(True), f.Not(f.Const(False))), f.Last())),
    ("Xa & WXb & Fc", f.And(f.And(f.Atom("Xa"), f.Atom("WXb")), f.Atom("Fc"))),
    ("((a))", a),
]


@pytest.mark.parametrize(("text", "expected"), PRECEDENCE, ids=[t for t, _ in PRECEDENCE])
def test_precedence_ladder(text, expected):
    node, diagnostics = parse_formula(text)
    assert diagnostics == []
    assert to_formula(node) == expected


def test_formula_spans_point_at_the_text():
    node, _ = parse_formula("F a  U b")
    assert (node.span.col, node.span.end_col) == (1, 9)
    assert (node.left.span.col, node.left.arg.span.col, node.right.span.col) == (1, 3, 8)


def test_a_keyword_is_not_an_atom():
    _, diagnostics = parse_formula("a & U")
    (d,) = diagnostics
    assert (d.code, d.message, d.span.col) == ("E001", "unexpected 'U'", 5)
    assert d.hints == (
        "expected one of: '!', '(', 'F', 'G', 'WX', 'X', 'false', 'last', 'true', a proposition name",
    )


def test_end_of_file_names_what_is_missing():
    _, diagnostics = parse_document('task t "x"\nobjective F a', "eof.agcl")
    (d,) = diagnostics
    assert (d.code, d.span.line, d.span.col, d.message) == ("E003", 2, 14, "unexpected end of file")
    assert "';'" in d.hints[0]


def test_comments_and_blank_lines_are_ignored():
    doc, diagnostics = parse_document('// a\ntask t /* b\n c */ "x" // d\n', "c.agcl")
    assert diagnostics == [] and doc.header.description.value == "x"


def test_string_escapes():
    doc, _ = parse_document('task t "say \\"hi\\" \\\\ \\n"', "s.agcl")
    assert doc.header.description.value == 'say "hi" \\ \\n'


MANY_SYNTAX_ERRORS = """\
task t "x"
oomdp { class a { n: int in [0, 1] } }
propositions { p = event "e"; }
objective F p & ;
target { initial { a.n = 0; } }
/* a comment naming a section:
training */
environment "training" { max_steps 3; }
"""


def test_each_later_section_reports_its_own_syntax_error():
    _, diagnostics = parse_document(MANY_SYNTAX_ERRORS, "many.agcl")
    assert [(d.code, d.span.line, d.span.col, d.message) for d in diagnostics] == [
        ("E001", 2, 36, "unexpected '}'"),
        ("E001", 4, 17, "unexpected ';'"),
        ("E001", 8, 36, "unexpected number '3'"),
    ]
    assert diagnostics[2].hints == ("expected one of: '.', '='",)  # a setting key may be dotted


def test_a_dotted_setting_key_is_one_name():
    doc, diagnostics = parse_document(
        'task t\nenvironment "agcl/Crafting-v0" { recipe.trees = 3; max_steps = 9; }\n', "d.agcl"
    )
    assert not diagnostics
    (env,) = [s for s in doc.sections if type(s).__name__ == "Environment"]
    key = env.settings[0].key
    assert key.text == "recipe.trees" and (key.span.col, key.span.end_col) == (34, 46)


def test_the_grammars_are_found_in_a_checkout_and_in_an_installed_package(tmp_path, monkeypatch):
    from importlib import resources

    from agcl_dsl import parser

    assert (parser.grammar_dir() / "agcl.lark").is_file()  # the checkout: top-level grammars/
    installed = tmp_path / "agcl_dsl"
    (installed / "grammars").mkdir(parents=True)
    monkeypatch.setattr(resources, "files", lambda package: installed)
    assert parser.grammar_dir() == installed / "grammars"  # a wheel's copy comes first


def test_the_grammars_sections_are_the_asts():
    """agcl.lark's `section` alternatives are the rules named by `ast.SECTION_NAMES`, in its order; each of
    those rules opens with its name as a keyword."""
    from agcl_dsl import ast
    from agcl_dsl.parser import document_parser

    rules = document_parser().rules
    sections = [r.expansion[0].name for r in rules if r.origin.name == "section"]
    assert sections == list(ast.SECTION_NAMES.values())
    patterns = {t.name: t.pattern.value for t in document_parser().terminals}
    for name in sections:
        alternatives = [r for r in rules if r.origin.name == name]
        assert alternatives and all(patterns[r.expansion[0].name] == name for r in alternatives)
