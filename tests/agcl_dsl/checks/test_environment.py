"""agcl_dsl.checks.environment's hindsight pass (E039): only an environment with a movable goal, and only
without action repeat; the shipped Panda example with the option set passes."""

from __future__ import annotations

from pathlib import Path

import pytest

from agcl_dsl.frontend import check_source

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


def _panda(environment: str = "") -> str:
    """The shipped Panda example (which sets `hindsight = true`) with `environment` added to its block."""
    text = (EXAMPLES / "panda.agcl").read_text()
    assert "  hindsight = true;" in text
    return text.replace("  max_steps = 100;", f"  max_steps = 100;\n  {environment}", 1)


@pytest.mark.parametrize("repeat", ["", "action_repeat = 1;"])
def test_the_panda_takes_hindsight_without_action_repeat(repeat):
    assert check_source(_panda(repeat), "panda.agcl").ok


def test_action_repeat_with_hindsight_is_e039_at_the_option():
    text = _panda("action_repeat = 2;")
    (d,) = check_source(text, "panda.agcl").diagnostics
    line = next(i for i, t in enumerate(text.splitlines(), 1) if "hindsight" in t)
    assert d.code == "E039" and (d.span.line, d.span.col) == (line, 15) and "action_repeat = 1" in d.hints[0]


@pytest.mark.parametrize("example", ["tree_and_rock", "turtlebot"])
def test_an_environment_without_a_movable_goal_is_e039(example):
    text = (
        (EXAMPLES / f"{example}.agcl").read_text().replace("training {", "training {\n  hindsight = true;", 1)
    )
    codes = [d.code for d in check_source(text, f"{example}.agcl").diagnostics]
    assert codes == ["E039"]
    assert check_source(text.replace("hindsight = true", "hindsight = false"), "x.agcl").ok
