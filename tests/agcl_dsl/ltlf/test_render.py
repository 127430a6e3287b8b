"""render_dfa: JSON round trip, dot and text with readable guards."""

from __future__ import annotations

import json

import pytest

from agcl_dsl.ltlf import families
from agcl_dsl.ltlf import formula as F
from agcl_dsl.ltlf.construct import to_dfa
from agcl_dsl.ltlf.dfa import DFA
from agcl_dsl.ltlf.render import guard_text, render_dfa


def test_json_round_trip_sorted_keys() -> None:
    dfa = to_dfa(families.pogo_stick())
    text = render_dfa(dfa, "json")
    data = json.loads(text)
    assert DFA.from_json(data) == dfa
    assert text == json.dumps(data, sort_keys=True, indent=2) + "\n"


def test_dot_has_states_and_readable_guards() -> None:
    dfa = to_dfa(F.And(F.Eventually(F.Atom("tree")), F.Eventually(F.Atom("rock"))))
    dot = render_dfa(dfa, "dot")
    assert dot.startswith("digraph dfa {")
    assert '[label="!rock & tree"]' in dot
    assert "doublecircle" in dot
    assert dot.count(" -> ") == len(dfa.edges) + 1


def test_text_lists_edges() -> None:
    dfa = to_dfa(F.Eventually(F.Atom("a")))
    text = render_dfa(dfa, "text")
    assert "0 -> 1: a" in text and "1 -> 1: true" in text and "0 -> 0: !a" in text


def test_guard_text_constants() -> None:
    assert guard_text(()) == "false"
    assert guard_text(((),)) == "true"
    assert guard_text(((("a", True),), (("b", False), ("c", True)))) == "a | !b & c"


def test_unknown_format() -> None:
    with pytest.raises(ValueError, match="unknown DFA format"):
        render_dfa(to_dfa(F.Atom("a")), "svg")  # type: ignore[arg-type]
