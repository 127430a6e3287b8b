"""The new settings of the curriculum and training blocks: `curriculum auto`, `minimise = total`, `shaping =
none | dfa_distance` — lowered into the model, printed and reparsed to the same tree and model, and a wrong
value is E028 at its line and column with the choices (and a did-you-mean)."""

from __future__ import annotations

from pathlib import Path

from agcl_dsl.ast import without_spans
from agcl_dsl.frontend import check_source
from agcl_dsl.parser import parse_document
from agcl_dsl.printer import format_document

POGO = (Path(__file__).resolve().parents[3] / "examples" / "pogo_stick.agcl").read_text()


def _text(kind: str = "auto", minimise: str = "total", shaping: str = "dfa_distance") -> str:
    text = POGO.replace("curriculum graph {", f"curriculum {kind} {{\n  minimise = {minimise};")
    return text.replace("training {", f"training {{\n  shaping = {shaping};")


def test_the_settings_lower_into_the_model():
    result = check_source(_text(), "auto.agcl")
    assert result.ok, result.errors
    m = result.model
    assert m is not None
    assert (m.curriculum.kind, m.curriculum.minimise, m.training.shaping) == ("auto", "total", "dfa_distance")
    plain = check_source(POGO, "pogo.agcl").model
    assert plain is not None and plain.training.shaping == "none" and plain.curriculum.minimise == "jump"


def test_printed_and_reparsed_to_the_same_tree_and_model():
    doc, _ = parse_document(_text(), "auto.agcl")
    printed = format_document(doc)
    again, _ = parse_document(printed, "auto.agcl")
    assert without_spans(again) == without_spans(doc)
    assert format_document(again) == printed
    a, b = check_source(_text(), "a.agcl").model, check_source(printed, "a.agcl").model
    assert a is not None and b is not None
    assert (a.curriculum, a.training) == (b.curriculum, b.training)
    assert "curriculum auto {" in printed and "shaping = dfa_distance;" in printed
    assert "minimise = total;" in printed


def test_an_empty_auto_block_is_a_curriculum():
    block = (
        "curriculum graph {\n  eta = 0.3;\n  jump = smooth;\n  samples_per_node = 25;\n  candidates = all;\n}"
    )
    text = POGO.replace(block, "curriculum auto { }")
    assert "curriculum auto { }" in text
    result = check_source(text, "auto.agcl")
    assert result.ok, result.errors
    assert result.model is not None and result.model.curriculum.kind == "auto"


def _error(text: str):
    result = check_source(text, "bad.agcl")
    assert not result.ok
    return result.errors[0]


def test_wrong_values_are_e028_at_their_place_with_the_choices():
    d = _error(_text(shaping="dfa_distnce"))
    assert d.code == "E028" and "dfa_distnce" in d.message
    line = next(i for i, s in enumerate(_text(shaping="dfa_distnce").splitlines(), 1) if "dfa_distnce" in s)
    assert d.span is not None and d.span.line == line and d.span.file == "bad.agcl"
    assert any("dfa_distance" in h for h in d.hints)
    d = _error(_text(minimise="totl"))
    assert d.code == "E028" and any("total" in h for h in d.hints)
    d = _error(_text(kind="autoo"))
    assert d.code == "E028" and any("auto" in h for h in d.hints)
