"""Rendering: position, severity and code, the source line with carets under the span, hints."""

from agcl_dsl.diagnostics import Diagnostic, render, render_all
from agcl_dsl.source import Span, excerpt

SOURCE = "task t\nobjective F tre & F rock;\n\tx = 1;\n"


def test_render_with_excerpt_and_hints():
    d = Diagnostic(
        "E012", "error", "proposition 'tre' is not declared", Span("t.agcl", 2, 13, 2, 16), ("a", "b")
    )
    assert render(d, SOURCE) == (
        "t.agcl:2:13: error[E012]: proposition 'tre' is not declared\n"
        " 2 | objective F tre & F rock;\n"
        "   |             ^^^\n"
        "  = hint: a\n"
        "  = hint: b"
    )


def test_tabs_are_kept_under_the_caret_and_multiline_spans_run_to_the_line_end():
    assert excerpt(SOURCE, Span("t", 3, 2, 3, 3)) == (" 3 | \tx = 1;", "   | \t^")
    assert excerpt(SOURCE, Span("t", 1, 5, 3, 1)) == (" 1 | task t", "   |     ^^")
    assert excerpt(SOURCE, Span("t", 9, 1, 9, 2)) == ()


def test_render_without_span_or_source():
    assert render(Diagnostic("W002", "warning", "odd", None)) == "warning[W002]: odd"
    gone = Diagnostic("E001", "error", "x", Span("/nonexistent/file.agcl", 1, 1, 1, 2))
    assert render(gone) == "/nonexistent/file.agcl:1:1: error[E001]: x"


def test_render_all_counts():
    ds = [Diagnostic("E001", "error", "x", None), Diagnostic("W001", "warning", "y", None)]
    assert render_all(ds).endswith("\n\n1 error, 1 warning")
    assert render_all([]) == ""
