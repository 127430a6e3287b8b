"""Printer round trips: generated ASTs print and reparse to an equal tree (spans aside), printing is
idempotent, and formulas printed with minimal parentheses reparse to the same formula (the precedence ladder).
"""

from hypothesis import given, settings
from hypothesis import strategies as st
from lark.lexer import PatternStr

from agcl_dsl import ast
from agcl_dsl.ast import NO_SPAN, without_spans
from agcl_dsl.lower import to_formula
from agcl_dsl.ltlf import formula as f
from agcl_dsl.parser import document_parser, parse_document, parse_formula
from agcl_dsl.printer import format_document, format_formula

KEYWORDS = frozenset(
    t.pattern.value
    for t in document_parser().terminals
    if isinstance(t.pattern, PatternStr) and t.pattern.value.isidentifier()
)
S = NO_SPAN

names = st.from_regex(r"\A[a-zA-Z_][a-zA-Z0-9_]{0,7}\Z").filter(lambda n: n not in KEYWORDS)
idents = names.map(lambda n: ast.Ident(n, S))
ints = st.integers(-(10**6), 10**6).map(lambda i: ast.Number(float(i), True, S))
reals = st.floats(-1e15, 1e15, allow_nan=False).map(lambda x: ast.Number(x, False, S))
numbers = ints | reals
strings = st.text(st.characters(blacklist_characters="\n\r", blacklist_categories=("Cs",)), max_size=12).map(
    lambda s: ast.String(s, S)
)
refs = st.builds(ast.Ref, idents, idents, st.just(S))

# ---- formulas ----
atoms = names.map(f.Atom)
leaves = atoms | st.sampled_from([f.Const(True), f.Const(False), f.Last()])
UNARY = [f.Not, f.Next, f.WeakNext, f.Eventually, f.Always]
BINARY = [f.And, f.Or, f.Implies, f.Iff, f.Until, f.Release, f.WeakUntil]
formulas = st.recursive(
    leaves,
    lambda sub: st.one_of(
        st.builds(lambda op, a: op(a), st.sampled_from(UNARY), sub),
        st.builds(lambda op, a, b: op(a, b), st.sampled_from(BINARY), sub, sub),
    ),
    max_leaves=12,
)

_OPS = {f.Not: "!", f.Next: "X", f.WeakNext: "WX", f.Eventually: "F", f.Always: "G"}
_BIN = {f.And: "&", f.Or: "|", f.Implies: "->", f.Iff: "<->", f.Until: "U", f.Release: "R", f.WeakUntil: "W"}


def to_ast(node: f.Formula) -> ast.FormulaNode:
    if isinstance(node, f.Atom):
        return ast.FAtom(node.name, S)
    if isinstance(node, f.Const):
        return ast.FConst(node.value, S)
    if isinstance(node, f.Last):
        return ast.FLast(S)
    if type(node) in _OPS:
        return ast.FUnary(_OPS[type(node)], to_ast(node.arg), S)
    return ast.FBinary(_BIN[type(node)], to_ast(node.left), to_ast(node.right), S)


# ---- documents ----
values = st.one_of(
    numbers,
    strings,
    idents,
    st.sampled_from(["any", "all", "true", "false"]).map(lambda n: ast.Ident(n, S)),
    st.builds(ast.RelativeValue, numbers, st.just(S)),
    st.builds(ast.ThresholdValue, idents, numbers, numbers, st.just(S)),
    st.builds(ast.FractionValue, numbers, st.none() | numbers, st.just(S)),
)
settings_ = st.lists(st.builds(ast.Setting, idents, values, st.just(S)), max_size=3).map(tuple)
ops = st.sampled_from([">=", "<=", ">", "<", "==", "!="])
conditions = st.builds(ast.Condition, refs, ops, numbers, st.just(S))
effects = st.builds(ast.Effect, refs, st.sampled_from(["+=", "-=", "="]), numbers, st.just(S))
params = st.builds(ast.ParamDecl, idents, idents, numbers, numbers, st.none() | idents, st.just(S))
classes = st.builds(ast.ClassDecl, idents, st.lists(params, max_size=3).map(tuple), st.booleans(), st.just(S))
noises = st.builds(ast.NoiseDecl, idents, settings_, st.just(S))
props = st.one_of(
    st.builds(ast.CollectProp, idents, idents, st.just(S)),
    st.builds(
        ast.EventProp,
        idents,
        strings,
        st.lists(conditions, max_size=2).map(tuple),
        st.lists(effects, max_size=2).map(tuple),
        st.just(S),
    ),
)
assigns = st.lists(st.builds(ast.Assign, refs, numbers, st.just(S)), max_size=3).map(tuple)
patterns = st.builds(
    ast.Pattern,
    st.sampled_from(["require", "forbid"]),
    st.lists(conditions, min_size=1, max_size=2).map(tuple),
    st.just(S),
)
sections = st.one_of(
    st.builds(ast.Oomdp, st.lists(classes | noises, max_size=3).map(tuple), st.just(S)),
    st.builds(ast.Propositions, st.lists(props, max_size=3).map(tuple), st.just(S)),
    st.builds(ast.Objective, formulas.map(to_ast), st.just(S)),
    st.builds(ast.Target, assigns, st.none() | assigns, st.just(S)),
    st.builds(ast.Environment, strings, settings_, st.just(S)),
    st.builds(
        ast.Curriculum,
        idents,
        st.lists(st.builds(ast.Setting, idents, values, st.just(S)) | patterns, max_size=3).map(tuple),
        st.just(S),
    ),
    st.builds(ast.Training, settings_, st.just(S)),
)
documents = st.builds(
    ast.Document,
    st.builds(ast.Header, idents, st.none() | strings, st.just(S)),
    st.lists(sections, max_size=6).map(tuple),
    st.just(S),
)


@given(documents)
@settings(max_examples=400, deadline=None)
def test_printed_documents_reparse_to_the_same_tree(doc):
    text = format_document(doc)
    parsed, diagnostics = parse_document(text, "generated.agcl")
    assert diagnostics == [], text
    assert without_spans(parsed) == doc
    assert format_document(parsed) == text  # idempotent


@given(formulas)
@settings(max_examples=400, deadline=None)
def test_printed_formulas_reparse_to_the_same_formula(formula):
    text = format_formula(formula)
    node, diagnostics = parse_formula(text)
    assert diagnostics == [], text
    assert to_formula(node) == formula


@given(formulas)
@settings(max_examples=200, deadline=None)
def test_parentheses_are_minimal(formula):
    """Dropping any pair of parentheses the printer wrote changes the parsed formula (or breaks parsing)."""
    text = format_formula(formula)
    stack, pairs = [], []
    for i, ch in enumerate(text):
        if ch == "(":
            stack.append(i)
        elif ch == ")":
            pairs.append((stack.pop(), i))
    for i, j in pairs:
        node, diagnostics = parse_formula(text[:i] + " " + text[i + 1 : j] + " " + text[j + 1 :])
        assert diagnostics or to_formula(node) != formula
