"""Robustness: mutated examples never raise; every failure is a diagnostic, and diagnostics always render.

Mutations: deleted, duplicated and swapped tokens; random bytes spliced in (often not UTF-8); numbers made
huge; objectives nested deeply. 2,400 cases in all (no DFA is built here).
"""

import re
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from agcl_dsl.checks.effects import check_effects
from agcl_dsl.diagnostics import render
from agcl_dsl.frontend import CheckResult, check_bytes
from agcl_dsl.parser import parse_document, scan_comments
from agcl_dsl.printer import format_document

EXAMPLES = {p.name: p.read_text() for p in sorted((Path(__file__).parents[2] / "examples").glob("*.agcl"))}
TOKEN = re.compile(r"\w+|\"[^\"\n]*\"|//[^\n]*|<->|->|[+\-]=|[<>=!]=|\S")
CODE = re.compile(r"^[EW]0\d\d$")
AST_LEVEL_MODEL_PASSES = (check_effects,)  # the model passes that build no DFA (kept fast)
SETTINGS = settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])

examples = st.sampled_from(sorted(EXAMPLES))


def tokens(text: str) -> list[tuple[int, int]]:
    return [m.span() for m in TOKEN.finditer(text)]


def assert_handled(data: bytes, name: str) -> CheckResult:
    result = check_bytes(data, name, model_passes=AST_LEVEL_MODEL_PASSES)  # must not raise
    assert isinstance(result, CheckResult)
    assert all(CODE.match(d.code) for d in result.diagnostics)
    assert (result.model is None) == bool(result.errors)
    source = data.decode("utf-8", errors="replace")
    for d in result.diagnostics:
        assert render(d, source).count(f"[{d.code}]") == 1
    return result


@st.composite
def token_edits(draw):
    name = draw(examples)
    text = EXAMPLES[name]
    spans = tokens(text)
    for _ in range(draw(st.integers(1, 3))):
        spans = tokens(text)
        i, j = sorted(draw(st.lists(st.integers(0, len(spans) - 1), min_size=2, max_size=2)))
        (a, b), (c, d) = spans[i], spans[j]
        kind = draw(st.sampled_from(["delete", "duplicate", "swap"]))
        if kind == "delete":
            text = text[:a] + text[b:]
        elif kind == "duplicate":
            text = text[:b] + " " + text[a:b] + text[b:]
        elif i != j:
            text = text[:a] + text[c:d] + text[b:c] + text[a:b] + text[d:]
    return name, text.encode()


@given(token_edits())
@SETTINGS
def test_token_edits_give_diagnostics_not_exceptions(case):
    name, data = case
    assert_handled(data, name)
    text = data.decode()
    doc, diagnostics = parse_document(text, name)
    if doc is not None and not diagnostics:  # still parses: formatting is stable, comments included
        once = format_document(doc, scan_comments(text))
        again, _ = parse_document(once, name)
        assert format_document(again, scan_comments(once)) == once


@given(examples, st.binary(min_size=1, max_size=12), st.floats(0, 1))
@SETTINGS
def test_random_bytes_give_diagnostics(name, junk, where):
    data = EXAMPLES[name].encode()
    at = int(where * len(data))
    result = assert_handled(data[:at] + junk + data[at:], name)
    try:
        (data[:at] + junk).decode("utf-8")
    except UnicodeDecodeError:
        assert [d.code for d in result.diagnostics] == ["E004"]


def _in_code(text: str, at: int) -> bool:
    """Not inside a string or a comment (the examples keep both on one line)."""
    line = text[text.rfind("\n", 0, at) + 1 : at]
    return line.count('"') % 2 == 0 and "//" not in line


@given(examples, st.integers(0, 200), st.integers(16, 6000), st.sampled_from(["", "-", "0.", "1e"]))
@SETTINGS
def test_huge_numbers_give_diagnostics(name, which, digits, prefix):
    text = EXAMPLES[name]
    numbers = [m for m in re.finditer(r"(?<![\w.])\d+(\.\d+)?", text) if _in_code(text, m.start())]
    m = numbers[which % len(numbers)]
    huge = prefix + "9" * digits
    result = assert_handled((text[: m.start()] + huge + text[m.end() :]).encode(), name)
    if prefix in ("", "1e"):  # still a number token, now beyond ±10^15
        assert "E006" in [d.code for d in result.diagnostics]


@given(examples, st.integers(1, 4000), st.sampled_from(["F(", "!(", "X ", "(", "G !"]))
@SETTINGS
def test_deep_nesting_gives_a_diagnostic(name, depth, opener):
    text = EXAMPLES[name]
    start = re.search(r"^objective", text, re.M).end()
    end = text.index(";", start)
    closer = ")" if "(" in opener else ""
    nested = opener * depth + "(" + text[start:end] + ")" + closer * depth
    result = assert_handled((text[:start] + " " + nested + text[end:]).encode(), name)
    codes = [d.code for d in result.diagnostics]
    assert codes == [] or codes == ["E007"]
