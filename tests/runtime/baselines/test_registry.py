"""The methods' registry: one `Method` per name, single-task methods built from their job function alone."""

from __future__ import annotations

import pytest

from runtime.baselines import METHODS, SINGLE_TASK, Method, method_function, single_task
from runtime.baselines.qrm import run as qrm_run


def test_every_entry_is_its_name_and_names_its_code_once():
    for name, method in METHODS.items():
        assert method.name == name
        assert (method.runs is None) != (method.trains is None)
    assert {"scratch", "gsrs"} == SINGLE_TASK
    with pytest.raises(ValueError, match="either"):
        Method("broken")


def test_run_functions_are_the_modules_own_or_the_shared_single_task_run():
    assert method_function("qrm") is qrm_run
    assert callable(method_function("gsrs"))
    assert single_task("gsrs") is METHODS["gsrs"]
    with pytest.raises(ValueError, match="does not train a single task"):
        single_task("qrm")
    with pytest.raises(ValueError, match="unknown method"):
        method_function("nope")
