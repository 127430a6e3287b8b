"""Text → AST: one cached LALR parser per grammar (propagate_positions), lark errors → Diagnostics.

`parse_document` returns the `Document` (or None) and the diagnostics met on the way: a syntax error (E001,
E002, E003) names what was found and, in plain words, what was expected there; nesting deeper than
`MAX_NESTING` is refused (E007) before any recursive pass could overflow Python's stack.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.lexer import PatternStr

import agcl_dsl
from agcl_dsl import ast
from agcl_dsl.build import FormulaBuilder, make_transformer, span_of
from agcl_dsl.diagnostics import Diagnostic
from agcl_dsl.source import Span

GRAMMARS = Path(agcl_dsl.__file__).parent.parent / "grammars"
MAX_NESTING = 200
_MAX_EXPECTED = 10

# Plain words for the grammar's pattern terminals (string terminals are shown quoted, as written).
_WORDS = {
    "IDENT": "a name",
    "NUMBER": "a number",
    "STRING": "a string in double quotes",
    "ATOM": "a proposition name",
    "$END": "the end of the file",
}


@cache
def document_parser() -> Lark:
    return Lark.open(
        str(GRAMMARS / "agcl.lark"), parser="lalr", propagate_positions=True, maybe_placeholders=True
    )


@cache
def formula_parser() -> Lark:
    return Lark.open(str(GRAMMARS / "ltlf.lark"), parser="lalr", start="formula", propagate_positions=True)


def parse_document(text: str, file: str) -> tuple[ast.Document | None, list[Diagnostic]]:
    diagnostics: list[Diagnostic] = []
    if not text.strip():
        return None, [Diagnostic("E005", "error", "the file is empty", Span(file, 1, 1, 1, 1), _EMPTY_HINTS)]
    tree = _parse(document_parser(), text, file, diagnostics)
    if tree is None or not _shallow_enough(tree, file, diagnostics):
        return None, diagnostics
    doc = make_transformer(file, diagnostics).transform(tree)
    return doc, diagnostics


def parse_formula(text: str, file: str = "<formula>") -> tuple[ast.FormulaNode | None, list[Diagnostic]]:
    """Parse a bare LTLf formula (the `formula` rule of ltlf.lark)."""
    diagnostics: list[Diagnostic] = []
    tree = _parse(formula_parser(), text, file, diagnostics)
    if tree is None or not _shallow_enough(tree, file, diagnostics):
        return None, diagnostics
    if isinstance(tree, Token):  # a bare atom is inlined by the `?` rules
        return ast.FAtom(str(tree), span_of(file, tree)), diagnostics
    return FormulaBuilder(file, diagnostics).transform(tree), diagnostics


_EMPTY_HINTS = ('a task file starts with `task <name> "<description>"`; see docs/language.md',)


def scan_comments(text: str, file: str = "") -> tuple[ast.Comment, ...]:
    """Every comment of `text` in order (strings are skipped: a `//` inside quotes is not a comment).

    A block comment's later lines are kept relative to its first line's indentation."""
    comments: list[ast.Comment] = []
    i, line, line_start = 0, 1, 0
    while i < len(text):
        ch = text[i]
        if ch == "\n":
            line, line_start = line + 1, i + 1
            i += 1
        elif ch == '"':
            i = _string_end(text, i)
        elif text.startswith("//", i) or text.startswith("/*", i):
            block = text[i + 1] == "*"
            close = text.find("*/", i + 2) if block else text.find("\n", i)
            end = len(text) if close < 0 else close + (2 if block else 0)
            body = text[i:end].rstrip()
            end_line = line + body.count("\n")
            end_col = len(body) - body.rfind("\n") if "\n" in body else i - line_start + 1 + len(body)
            col = i - line_start + 1
            comments.append(ast.Comment(_dedent(body, col - 1), Span(file, line, col, end_line, end_col)))
            if "\n" in body:
                line, line_start = end_line, i + body.rfind("\n") + 1
            i = end
        else:
            i += 1
    return tuple(comments)


def _dedent(body: str, indent: int) -> str:
    """A block comment's later lines lose the indentation of its first (so reprinting it is stable)."""
    first, *rest = body.split("\n")
    return "\n".join([first] + [line[min(indent, len(line) - len(line.lstrip(" "))) :] for line in rest])


def _string_end(text: str, start: int) -> int:
    i = start + 1
    while i < len(text) and text[i] not in '"\n':
        i += 2 if text[i] == "\\" else 1
    return i + 1 if i < len(text) and text[i] == '"' else i


def _parse(parser: Lark, text: str, file: str, diagnostics: list[Diagnostic]) -> Tree | None:
    try:
        return parser.parse(text)
    except UnexpectedInput as e:
        diagnostics.append(syntax_diagnostic(parser, e, text, file))
        return None


def syntax_diagnostic(parser: Lark, e: UnexpectedInput, text: str, file: str) -> Diagnostic:
    words = _terminal_words(parser)
    if isinstance(e, UnexpectedToken):
        expected = e.accepts or e.expected
        tok = e.token
        if tok.type == "$END":
            line, col = _end_position(text)
            return Diagnostic(
                "E003",
                "error",
                "unexpected end of file",
                Span(file, line, col, line, col + 1),
                _expected_hint(expected, words),
            )
        span = span_of(file, tok)
        return Diagnostic(
            "E001", "error", f"unexpected {_describe(tok, words)}", span, _expected_hint(expected, words)
        )
    if isinstance(e, UnexpectedCharacters):
        ch = text[e.pos_in_stream] if e.pos_in_stream < len(text) else ""
        span = Span(file, e.line, e.column, e.line, e.column + 1)
        return Diagnostic(
            "E002", "error", f"unexpected character {ch!r}", span, _expected_hint(e.allowed or set(), words)
        )
    line, col = getattr(e, "line", 1), getattr(e, "column", 1)
    return Diagnostic("E001", "error", "syntax error", Span(file, line, col, line, col + 1))


def _describe(tok: Token, words: dict[str, str]) -> str:
    value = str(tok)
    shown = value if len(value) <= 30 else value[:27] + "..."
    kind = words.get(tok.type, "")
    if kind.startswith("'") or not kind:
        return f"'{shown}'"
    noun = kind.removeprefix("a ").removeprefix("an ")
    return f"{noun} '{shown}'"


def _expected_hint(expected: set[str] | frozenset[str], words: dict[str, str]) -> tuple[str, ...]:
    described = sorted({words.get(name, name) for name in expected})
    if not described:
        return ()
    if len(described) > _MAX_EXPECTED:
        described = described[:_MAX_EXPECTED] + ["…"]
    if len(described) == 1:
        return (f"expected {described[0]}",)
    return (f"expected one of: {', '.join(described)}",)


@cache
def _terminal_words(parser: Lark) -> dict[str, str]:
    words = {}
    for term in parser.terminals:
        base = term.name.rpartition("__")[2]
        if isinstance(term.pattern, PatternStr):
            words[term.name] = f"'{term.pattern.value}'"
        else:
            words[term.name] = _WORDS.get(base, base.lower())
    words["$END"] = _WORDS["$END"]
    return words


def _end_position(text: str) -> tuple[int, int]:
    stripped = text.rstrip()
    line = stripped.count("\n") + 1
    col = len(stripped) - (stripped.rfind("\n") + 1) + 1
    return line, col


def _shallow_enough(tree: Tree, file: str, diagnostics: list[Diagnostic]) -> bool:
    """False (with E007) when the tree nests deeper than MAX_NESTING; walks with an explicit stack."""
    stack: list[tuple[Tree | Token, int]] = [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        if not isinstance(node, Tree):
            continue
        if depth > MAX_NESTING:
            meta = node.meta
            span = Span(file, meta.line, meta.column, meta.line, meta.column + 1) if not meta.empty else None
            diagnostics.append(
                Diagnostic(
                    "E007",
                    "error",
                    f"expression nested more than {MAX_NESTING} levels deep",
                    span,
                    ("split the formula or remove redundant parentheses",),
                )
            )
            return False
        stack.extend((child, depth + 1) for child in node.children)
    return True
