"""The diagnostic of a user's mistake in a compile, placed at the part of the file a setting key names."""

from __future__ import annotations

from agcl_dsl.diagnostics import AgclError, Diagnostic
from agcl_dsl.model import Model


def error_at(model: Model, code: str, message: str, key: str, *hints: str) -> AgclError:
    """A diagnostic at the part of the file `key` names; a setting of a section the file leaves out (a
    default: no `curriculum` section) is reported at the task's header, with a hint to declare it."""
    span = model.span(key)
    if span is None:
        section, _, setting = key.partition(".")
        span = model.span("task")
        head = f"curriculum {model.curriculum.kind}" if section == "curriculum" else section
        declare = f"{head} {{ {setting} = ...; }}" if setting else f"{head} {{ ... }}"
        hints += (f"the file has no `{section}` section, so its defaults apply; add `{declare}`",)
    return AgclError([Diagnostic(code, "error", message, span, tuple(hints))])
