"""Text → AST: one cached LALR parser per grammar (propagate_positions), lark errors → Diagnostics.

`parse_document` returns the `Document` (or None) and the diagnostics met on the way: a syntax error (E001,
E002, E003) names what was found and, in plain words, what was expected there, and each later section is
then parsed alone so that its own syntax errors are reported in the same run; nesting deeper than
`MAX_NESTING` is refused (E007) before any recursive pass could overflow Python's stack.
"""

from __future__ import annotations

import difflib
import re
import unicodedata
from functools import cache
from importlib import resources
from pathlib import Path

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.lexer import PatternStr

import agcl_dsl
from agcl_dsl import ast
from agcl_dsl.diagnostics import Diagnostic
from agcl_dsl.source import Span
from agcl_dsl.tree_to_ast import FormulaBuilder, make_transformer, span_of


def grammar_dir() -> Path:
    """Where the grammars are: inside the installed package (`agcl_dsl/grammars/`, a wheel's copy made by
    setup.py), else the source checkout's top-level `grammars/` (their source; editable installs)."""
    installed = resources.files("agcl_dsl") / "grammars"
    if installed.is_dir():
        return Path(str(installed))
    return Path(agcl_dsl.__file__).resolve().parent.parent / "grammars"


GRAMMARS = grammar_dir()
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
        str(GRAMMARS / "agcl.lark"),
        parser="lalr",
        start=["start", "section"],
        propagate_positions=True,
        maybe_placeholders=True,
    )


@cache
def formula_parser() -> Lark:
    return Lark.open(str(GRAMMARS / "ltlf.lark"), parser="lalr", start="formula", propagate_positions=True)


def parse_document(text: str, file: str) -> tuple[ast.Document | None, list[Diagnostic]]:
    diagnostics: list[Diagnostic] = []
    if not text.strip():
        return None, [Diagnostic("E005", "error", "the file is empty", Span(file, 1, 1, 1, 1), _EMPTY_HINTS)]
    parser = document_parser()
    try:
        tree = parser.parse(text, start="start")
    except UnexpectedInput as e:
        first = syntax_diagnostic(parser, e, text, file)
        return None, [first, *_later_section_errors(text, file, first)]
    if not _shallow_enough(tree, file, diagnostics):
        return None, diagnostics
    doc = make_transformer(file, diagnostics).transform(tree)
    return doc, diagnostics


def parse_section(text: str, file: str) -> tuple[ast.Section | None, list[Diagnostic]]:
    """One section alone (`training { lr = 0.001; }`), as the document's parser reads it."""
    diagnostics: list[Diagnostic] = []
    parser = document_parser()
    try:
        tree = parser.parse(text, start="section")
    except UnexpectedInput as e:
        return None, [syntax_diagnostic(parser, e, text, file)]
    section = make_transformer(file, diagnostics).transform(tree)
    return section, diagnostics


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


SECTION_KEYWORDS = tuple(ast.SECTION_NAMES.values())
_SECTION_LINE = re.compile(r"[ \t]*(?:" + "|".join(SECTION_KEYWORDS) + r")\b")


def _later_section_errors(text: str, file: str, first: Diagnostic) -> list[Diagnostic]:
    """After a syntax error, one more per later section: each section that starts a line after the error is
    parsed on its own (the rest of the text blanked out, so positions stay), so one run reports them all."""
    assert first.span is not None
    bounds = [*_section_starts(text), len(text)]
    found = []
    for start, end in zip(bounds, bounds[1:], strict=False):
        line = text.count("\n", 0, start) + 1
        if line <= first.span.line:
            continue
        alone = _BLANK.sub(" ", text[:start]) + text[start:end] + _BLANK.sub(" ", text[end:])
        try:
            document_parser().parse(alone, start="section")
        except UnexpectedInput as e:
            found.append(syntax_diagnostic(document_parser(), e, alone, file))
    return found


_BLANK = re.compile(r"[^\n]")


def _section_starts(text: str) -> list[int]:
    """Offsets of section keywords that begin a line outside braces, strings and comments."""
    starts: list[int] = []
    depth = 0
    for kind, a, b in _segments(text):
        if kind != "code":
            continue
        for i in range(a, b):
            if depth == 0 and (i == 0 or text[i - 1] == "\n"):
                m = _SECTION_LINE.match(text, i, b)
                if m is not None:
                    starts.append(i + len(m.group()) - len(m.group().lstrip()))
            depth += {"{": 1, "}": -1}.get(text[i], 0)
    return starts


def _segments(text: str) -> list[tuple[str, int, int]]:
    """`text` cut into ("code" | "string" | "comment", start, end) pieces, in order."""
    pieces: list[tuple[str, int, int]] = []
    i = code = 0
    while i < len(text):
        if text[i] == '"':
            end, kind = _string_end(text, i), "string"
        elif text.startswith("/*", i):
            close = text.find("*/", i + 2)
            end, kind = (len(text) if close < 0 else close + 2), "comment"
        elif text.startswith("//", i):
            close = text.find("\n", i)
            end, kind = (len(text) if close < 0 else close), "comment"
        else:
            i += 1
            continue
        pieces += [("code", code, i), (kind, i, end)]
        i = code = end
    pieces.append(("code", code, len(text)))
    return pieces


def scan_comments(text: str, file: str = "") -> tuple[ast.Comment, ...]:
    """Every comment of `text` in order (strings are skipped: a `//` inside quotes is not a comment).

    A block comment's later lines are kept relative to its first line's indentation."""
    comments: list[ast.Comment] = []
    for kind, a, b in _segments(text):
        if kind != "comment":
            continue
        body = text[a:b].rstrip()
        line = text.count("\n", 0, a) + 1
        col = a - (text.rfind("\n", 0, a) + 1) + 1
        last = body.rfind("\n")
        end_line, end_col = line + body.count("\n"), (len(body) - last if last >= 0 else col + len(body))
        comments.append(ast.Comment(_dedent(body, col - 1), Span(file, line, col, end_line, end_col)))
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
        expected = set(e.expected) | set(e.accepts or ())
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
            "E001",
            "error",
            f"unexpected {_describe(tok, words, expected)}",
            span,
            _keyword_hint(tok, expected, words) + _expected_hint(expected, words),
        )
    if isinstance(e, UnexpectedCharacters):
        ch = text[e.pos_in_stream] if e.pos_in_stream < len(text) else ""
        span = Span(file, e.line, e.column, e.line, e.column + 1)
        return Diagnostic(
            "E002",
            "error",
            f"unexpected character {ch!r}",
            span,
            _invisible_hint(ch) + _expected_hint(e.allowed or set(), words),
        )
    line, col = getattr(e, "line", 1), getattr(e, "column", 1)
    return Diagnostic("E001", "error", "syntax error", Span(file, line, col, line, col + 1))


_NAME_TERMINALS = ("IDENT", "ATOM")


def _is_name(tok: Token) -> bool:
    return tok.type.rpartition("__")[2] in _NAME_TERMINALS


def _describe(tok: Token, words: dict[str, str], expected: set[str] | frozenset[str] = frozenset()) -> str:
    value = str(tok)
    shown = value if len(value) <= 30 else value[:27] + "..."
    if _is_name(tok) and tok.type not in expected:
        return f"name '{shown}'"  # the lexer's kind of name means nothing where no name may stand
    kind = words.get(tok.type, "")
    if kind.startswith("'") or not kind:
        return f"'{shown}'"
    noun = kind.removeprefix("a ").removeprefix("an ")
    return f"{noun} '{shown}'"


def _keyword_hint(tok: Token, expected: set[str] | frozenset[str], words: dict[str, str]) -> tuple[str, ...]:
    """`did you mean 'objective'?` when a name stands where a keyword was expected and is close to one
    (a misspelt section keyword, setting or operator word)."""
    if not _is_name(tok) or tok.type in expected:
        return ()
    keywords = [w.strip("'") for name in expected if (w := words.get(name, "")).startswith("'")]
    close = difflib.get_close_matches(str(tok), [k for k in keywords if k.isidentifier()], n=1, cutoff=0.6)
    return (f"did you mean '{close[0]}'?",) if close else ()


def _invisible_hint(ch: str) -> tuple[str, ...]:
    """A character that prints as nothing or as a line break, named (U+2028 LINE SEPARATOR, …)."""
    if not ch or ch.isprintable() and not ch.isspace():
        return ()
    name = unicodedata.name(ch, "a control character")
    return (
        f"this is an invisible character (U+{ord(ch):04X} {name}); delete it or use a space or a line break",
    )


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
                    (
                        "each operator adds a level, and so does each link of a long `a & b & …` chain;"
                        " split the objective into shorter parts",
                    ),
                )
            )
            return False
        stack.extend((child, depth + 1) for child in node.children)
    return True
