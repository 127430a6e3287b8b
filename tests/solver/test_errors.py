"""solver.errors: a diagnostic at the setting's span, or at the task's header with a hint to declare it."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from agcl_dsl.frontend import load_model
from solver.errors import error_at

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_a_written_setting_is_pointed_at():
    model = load_model(EXAMPLES / "pogo_stick.agcl")
    (d,) = error_at(model, "E104", "η admits nothing", "curriculum.eta", "raise `eta`").diagnostics
    assert (d.code, d.severity, d.span, d.hints) == (
        "E104",
        "error",
        model.span("curriculum.eta"),
        ("raise `eta`",),
    )


def test_a_default_is_reported_at_the_task_with_a_hint_to_declare_it():
    model = load_model(EXAMPLES / "pogo_stick.agcl")
    bare = dataclasses.replace(
        model, spans=tuple(kv for kv in model.spans if not kv[0].startswith("curriculum"))
    )
    (d,) = error_at(bare, "E104", "η admits nothing", "curriculum.eta").diagnostics
    assert d.span == bare.span("task")
    assert d.hints[-1].endswith(f"add `curriculum {bare.curriculum.kind} {{ eta = ...; }}`")
