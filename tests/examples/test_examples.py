"""Every bundled example checks clean: no errors, no warnings, and a complete Model."""

from pathlib import Path

import pytest

from agcl_dsl.frontend import check_file

EXAMPLES = sorted((Path(__file__).parents[2] / "examples").glob("*.agcl"))


def test_the_examples_are_there():
    names = {p.name for p in EXAMPLES}
    assert {
        "tree_and_rock.agcl",
        "pogo_stick.agcl",
        "pogo_distractor.agcl",
        "pogo_noisy.agcl",
        "pogo_subset.agcl",
        "turtlebot.agcl",
        "panda.agcl",
    } <= names


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_example_checks_clean(path: Path):
    result = check_file(path)
    assert result.diagnostics == ()
    m = result.model
    assert m is not None
    refs = [ref for ref, _, _ in m.params()]
    assert [ref for ref, _ in m.target.initial] == sorted(refs)
    assert m.source_sha256 and m.span("objective") is not None
