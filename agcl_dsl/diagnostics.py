"""Diagnostics: a stable code, a severity, a message, a span and hints; `AgclError` carries a list of them."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from agcl_dsl.source import Span

Severity = Literal["error", "warning", "note"]


@dataclass(frozen=True, slots=True)
class Diagnostic:
    code: str  # stable, e.g. "E012"; warnings use "W…"
    severity: Severity
    message: str
    span: Span | None
    hints: tuple[str, ...] = ()


class AgclError(Exception):
    """A user's mistake: one or more diagnostics, rendered by the CLI, exit code 2."""

    def __init__(self, diagnostics: list[Diagnostic] | tuple[Diagnostic, ...]):
        self.diagnostics = tuple(diagnostics)
        super().__init__("; ".join(f"{d.code}: {d.message}" for d in self.diagnostics))
