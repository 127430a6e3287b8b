"""The registry of diagnostic codes (`agcl_dsl.codes`) is the one statement of every code: the source tree
writes exactly its live codes, docs/errors.md is its rendering, no other page of the docs keeps a table of
codes, every code the docs name is registered, and a diagnostic with an unregistered code cannot be made."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from agcl_dsl.clitools import EXIT_OK, EXIT_USER
from agcl_dsl.codes import CATEGORIES, CODES, UnregisteredCode, markdown, require
from agcl_dsl.diagnostics import Diagnostic, UserError

ROOT = Path(__file__).resolve().parents[2]
CODE = re.compile(r"\b[EW]\d{3}\b")
NOQA = re.compile(r"#\s*noqa\b.*$", re.MULTILINE)  # a linter's suppression names its rules, not ours
LAYERS = ("agcl_dsl", "solver", "runtime", "agcl")
LIVE = {c for c, entry in CODES.items() if not entry.retired}


def _source_codes() -> dict[str, set[str]]:
    """Per code written in a layer's Python source (comments and docstrings included), the files."""
    found: dict[str, set[str]] = {}
    for layer in LAYERS:
        for path in sorted((ROOT / layer).rglob("*.py")):
            if path.name == "codes.py" and path.parent.name == "agcl_dsl":
                continue
            for code in CODE.findall(NOQA.sub("", path.read_text(encoding="utf-8"))):
                found.setdefault(code, set()).add(path.relative_to(ROOT).as_posix())
    return found


def test_the_source_tree_writes_exactly_the_live_codes():
    written = _source_codes()
    assert "E012" in written and "W103" in written  # the scan sees the codes
    assert sorted(set(written) - LIVE) == [], {c: written[c] for c in set(written) - LIVE}
    assert sorted(LIVE - set(written)) == []  # a registered code nothing raises is a stale entry


def test_the_docs_table_is_the_registry():
    assert (ROOT / "docs" / "errors.md").read_text(encoding="utf-8") == markdown(), (
        "docs/errors.md is stale: python -m agcl_dsl.codes > docs/errors.md"
    )


def test_the_rendered_table_lists_each_code_once_with_its_meaning():
    rows = re.findall(r"^\| ([EW]\d{3}) \| (.*?) \| (.*?) \| (.*?) \|$", markdown(), re.MULTILINE)
    assert len(rows) == len({r[0] for r in rows}) == len(CODES)
    assert {r[0]: r[1] for r in rows} == {c: e.meaning for c, e in CODES.items()}
    assert {r[0]: r[3] for r in rows if not CODES[r[0]].retired} == {
        c: str(EXIT_USER if c.startswith("E") else EXIT_OK) for c in LIVE
    }


def _doc_pages() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def test_no_other_page_keeps_a_table_of_codes():
    row = re.compile(r"^\|\s*[EW]\d{3}\s*\|", re.MULTILINE)
    assert [p.name for p in _doc_pages() if row.search(p.read_text(encoding="utf-8"))] == ["errors.md"]


def test_every_code_the_docs_name_is_registered():
    named = {
        c: p.relative_to(ROOT).as_posix() for p in _doc_pages() for c in CODE.findall(p.read_text("utf-8"))
    }
    assert {c: where for c, where in named.items() if c not in CODES} == {}


def test_the_registry_is_well_formed():
    assert set(CATEGORIES) == {e.category for e in CODES.values()}
    for code, entry in CODES.items():
        assert entry.code == code and CODE.fullmatch(code)
        assert entry.meaning and "\n" not in entry.meaning and "|" not in entry.meaning
        assert entry.where and "|" not in entry.where


def test_a_diagnostic_or_error_with_an_unregistered_code_cannot_be_made():
    Diagnostic("E012", "error", "fine", None)
    Diagnostic("W001", "warning", "fine", None)
    with pytest.raises(UnregisteredCode, match="E999"):
        Diagnostic("E999", "error", "no such code", None)
    with pytest.raises(UnregisteredCode, match="warning"):
        Diagnostic("W001", "error", "a warning's code on an error", None)
    with pytest.raises(UnregisteredCode, match="E040"):  # retired: never raised again
        require("E040")
    with pytest.raises(UnregisteredCode):
        UserError("no such code", code="E999")
    assert UserError("the root's own").code == "E300"
