"""Diagnostics: a stable code, a severity, a message, a span and hints; `render` prints one the way compilers
do (position, source line, carets, hints).

`UserError` is the root of every mistake in a user's input, in every layer: it carries a code, a message, and
where the mistake is (a `span` in a .agcl file, or a `file` and a `path` in it: a JSON path such as
`$.curriculum.edges[0]` or a command-line option such as `--budget`) and hints. `AgclError` is the front
end's, carrying several diagnostics; solver and runtime subclass `UserError` for theirs (`PlanError`,
`EnvironmentConfigError`, ...). The command lines (`agcl_dsl.clitools`) exit 2 on a `UserError` and treat any
other exception as a bug (exit 70), so an error is a user's by its class, never by its message. Every code
is one of the registry's (`agcl_dsl.codes`): a diagnostic or error made with another is refused at once.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from agcl_dsl.codes import require
from agcl_dsl.source import Span, excerpt

Severity = Literal["error", "warning", "note"]


@dataclass(frozen=True, slots=True)
class Diagnostic:
    code: str  # stable, e.g. "E012"; warnings use "W…" (every one in `agcl_dsl.codes.CODES`)
    severity: Severity
    message: str
    span: Span | None
    hints: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        require(self.code, None if self.severity == "note" else self.severity)


# A hint for codes whose passes may give none (a syntax error where lark expects nothing in particular;
# E026/E027/E036/E038 come from checks/settings.py); the front end adds it to every diagnostic of such a
# code that has no hint of its own.
FALLBACK_HINTS: dict[str, str] = {
    "E001": "docs/language.md shows the form of each section; the error may come from just before here",
    "E002": "docs/language.md lists what may appear in a file (names, numbers, strings, comments)",
    "E003": "a block or statement is not finished: look for a missing `}`, `;` or `)`",
    "E026": "docs/language.md lists the form each setting takes (e.g. `threshold = success 0.8 over 40"
    " episodes;`, `eta = 0.3;`, `events_per_step = 1;`)",
    "E027": "docs/language.md lists the bounds of each setting (e.g. a success level lies in [0, 1], counts"
    " are at least 1)",
    "E036": "lower `min_tasks` or raise `max_tasks`",
    "E038": "add the setting to the block, e.g. `noise gaussian { sigma = range / 6; }`",
}


def with_fallback_hint(d: Diagnostic) -> Diagnostic:
    """`d`, with `FALLBACK_HINTS[d.code]` when it has no hint."""
    if d.hints or d.code not in FALLBACK_HINTS:
        return d
    return Diagnostic(d.code, d.severity, d.message, d.span, (FALLBACK_HINTS[d.code],))


class UserError(Exception):
    """A mistake in the user's input (exit 2): a stable code (`default_code` of the class unless given), a
    message, a span or a file and path, hints. `str()` is the located message; `diagnostics` renders it."""

    default_code = "E300"
    default_path: str | None = None

    def __init__(
        self,
        message: str,
        *,
        code: str | None = None,
        span: Span | None = None,
        file: str | Path | None = None,
        path: str | None = None,
        hints: tuple[str, ...] | list[str] = (),
    ):
        self.message = message
        self.code = require(code or self.default_code, "error").code
        self.span = span
        self.file = None if file is None else str(file)
        self.path = path if path is not None else self.default_path
        self.hints = tuple(hints)
        super().__init__(self.located())

    def __str__(self) -> str:
        return self.located()

    def located(self) -> str:
        """`file: path: message`, with the parts that are known."""
        return ": ".join(x for x in (self.file, self.path, self.message) if x)

    def at(self, file: str | Path) -> UserError:
        """This error, located in `file` when it has no span or file yet (for callers that know the file)."""
        if self.span is None and self.file is None:
            self.file = str(file)
        return self

    @property
    def diagnostics(self) -> tuple[Diagnostic, ...]:
        return (Diagnostic(self.code, "error", self.located(), self.span, self.hints),)

    def render(self) -> str:
        """What the command lines print: the diagnostic (`render_all` of them for several)."""
        return render_all(self.diagnostics) if len(self.diagnostics) > 1 else render(self.diagnostics[0])

    def with_hints(self, *hints: str) -> UserError:
        """The same error with more hints (raise it `from` the original)."""
        self.hints += hints
        return self


class AgclError(UserError):
    """The front end's mistakes: one or more diagnostics (the first error's code and span are the error's)."""

    def __init__(self, diagnostics: list[Diagnostic] | tuple[Diagnostic, ...]):
        self._diagnostics = tuple(diagnostics)
        first = next((d for d in self._diagnostics if d.severity == "error"), None)
        first = first or (self._diagnostics[0] if self._diagnostics else None)
        super().__init__(
            "; ".join(f"{d.code}: {d.message}" for d in self._diagnostics),
            code=first.code if first else None,
            span=first.span if first else None,
        )

    @property
    def diagnostics(self) -> tuple[Diagnostic, ...]:
        return self._diagnostics

    def render(self) -> str:
        return render_all(self._diagnostics)


def render(diagnostic: Diagnostic, source: str | None = None) -> str:
    """`file:line:col: error[E012]: message`, the source line with carets under the span, `= hint:` lines.

    `source` is the text the span points into; when it is None, the file the span names is read if it exists.
    """
    d = diagnostic
    head = f"{d.severity}[{d.code}]: {d.message}"
    lines = [f"{d.span}: {head}" if d.span is not None else head]
    if d.span is not None:
        text = source if source is not None else _read(d.span.file)
        if text is not None:
            lines += excerpt(text, d.span)
    lines += [f"  = hint: {h}" for h in d.hints]
    return "\n".join(lines)


def render_all(diagnostics: tuple[Diagnostic, ...] | list[Diagnostic], source: str | None = None) -> str:
    """Every diagnostic, then a count of errors and warnings (when there are any)."""
    files: dict[str, str | None] = {}
    blocks = []
    for d in diagnostics:
        text = source
        if text is None and d.span is not None:
            if d.span.file not in files:
                files[d.span.file] = _read(d.span.file)
            text = files[d.span.file]
        blocks.append(render(d, text))
    errors = sum(d.severity == "error" for d in diagnostics)
    warnings = sum(d.severity == "warning" for d in diagnostics)
    if errors or warnings:
        blocks.append(f"{_count(errors, 'error')}, {_count(warnings, 'warning')}")
    return "\n\n".join(blocks)


def _count(n: int, what: str) -> str:
    return f"{n} {what}" + ("" if n == 1 else "s")


def _read(file: str) -> str | None:
    """The file's text as the parser saw it: no newline translation (a lone "\r" stays), no BOM."""
    try:
        with Path(file).open(encoding="utf-8", errors="replace", newline="") as f:
            return f.read().removeprefix("\ufeff")
    except (OSError, ValueError):
        return None
