"""`scale` in the curriculum block: `linear` (default) or `log`, read into `Curriculum.scale`; a bad value is
an error at the value with the choices, a misspelt key gets a did-you-mean, and `agclc fmt` keeps it."""

from __future__ import annotations

import pytest

from agcl_dsl.checks.settings import SCALES
from agcl_dsl.frontend import check_source
from agcl_dsl.parser import parse_document, scan_comments
from agcl_dsl.printer import format_document
from tests.agcl_dsl.test_golden_diagnostics import BASE

OLD = "jump = smooth;"


def _source(setting: str) -> str:
    assert OLD in BASE
    return BASE.replace(OLD, f"{OLD} {setting}", 1)


def test_default_is_linear_and_each_scale_is_read():
    base = check_source(BASE, "k.agcl")
    assert base.model is not None and base.model.curriculum.scale == "linear"
    for scale in SCALES:
        got = check_source(_source(f"scale = {scale};"), "k.agcl")
        assert got.diagnostics == ()
        assert got.model is not None and got.model.curriculum.scale == scale


@pytest.mark.parametrize(
    ("value", "code", "message"),
    [
        ("lg", "E028", "unknown scale 'lg'"),
        ("2", "E026", "'scale' expects a name, not the number 2"),
        ('"log"', "E026", "'scale' expects a name, not a string"),
    ],
)
def test_a_bad_value_is_an_error_at_the_value(value, code, message):
    text = _source(f"scale = {value};")
    result = check_source(text, "k.agcl")
    (d,) = result.diagnostics
    assert result.model is None
    assert d.code == code and d.message == message
    assert text.splitlines()[d.span.line - 1][d.span.col - 1 :].startswith(value)
    if code == "E028":
        assert d.hints == ("did you mean 'log'?", "choose one of: linear, log")


def test_a_misspelt_or_repeated_key_is_named():
    (d,) = check_source(_source("scales = log;"), "k.agcl").diagnostics
    assert d.code == "E019" and d.hints[0] == "did you mean 'scale'?"
    (d,) = check_source(_source("scale = log; scale = linear;"), "k.agcl").diagnostics
    assert d.code == "E018" and "'scale' is set twice" in d.message


def test_fmt_keeps_the_setting():
    text = _source("scale = log;")
    doc, _ = parse_document(text, "k.agcl")
    out = format_document(doc, scan_comments(text))
    assert "  scale = log;\n" in out
    got = check_source(out, "k.agcl")
    assert got.model is not None and got.model.curriculum.scale == "log"
