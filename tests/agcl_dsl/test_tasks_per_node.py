"""`tasks_per_node` in the curriculum block: an integer in [1, MAX_TASKS_PER_NODE], default 1, read into
`Curriculum.tasks_per_node`; a bad value is an error at the value, a misspelt key gets a did-you-mean."""

from __future__ import annotations

import pytest

from agcl_dsl.checks.settings import MAX_TASKS_PER_NODE
from agcl_dsl.frontend import check_source
from tests.agcl_dsl.test_golden_diagnostics import BASE

OLD = "jump = smooth;"


def _check(setting: str):
    assert OLD in BASE
    return check_source(BASE.replace(OLD, f"{OLD} {setting}", 1), "k.agcl")


def test_default_is_one_and_a_value_is_read():
    base = check_source(BASE, "k.agcl")
    assert base.model is not None and base.model.curriculum.tasks_per_node == 1
    got = _check("tasks_per_node = 3;")
    assert got.diagnostics == ()
    assert got.model is not None and got.model.curriculum.tasks_per_node == 3


@pytest.mark.parametrize(
    ("value", "code", "message"),
    [
        ("0", "E027", "'tasks_per_node' must be at least 1, not 0"),
        (str(MAX_TASKS_PER_NODE + 1), "E027", f"'tasks_per_node' must be at most {MAX_TASKS_PER_NODE}, not"),
        ("2.5", "E026", "'tasks_per_node' expects an integer, not 2.5"),
        ("many", "E026", "'tasks_per_node' expects an integer"),
    ],
)
def test_a_bad_value_is_an_error_at_the_value(value, code, message):
    result = _check(f"tasks_per_node = {value};")
    (d,) = result.diagnostics
    assert result.model is None
    assert d.code == code and d.message.startswith(message)
    line = BASE.replace(OLD, f"{OLD} tasks_per_node = {value};", 1).splitlines()[d.span.line - 1]
    assert line[d.span.col - 1 :].startswith(value)


def test_a_misspelt_key_gets_a_did_you_mean():
    (d,) = _check("task_per_node = 2;").diagnostics
    assert d.code == "E019"
    assert d.hints[0] == "did you mean 'tasks_per_node'?"
