"""The front end's entry points: `.agcl` text or file → `CheckResult` (a `Model` and/or diagnostics).

check_source(text, filename)  parse, build, run the check passes, lower, compile the objective's DFA (kept as
                              `Model.dfa`), run the model passes
check_file(path)              the same from a file's bytes (UTF-8, with a diagnostic when it is not)
read_source(path)             a file's text as the checks read it, or AgclError (E004, E008)
load_model(path)              the Model, or AgclError carrying every error diagnostic

Each takes `state_limit` (default `DEFAULT_STATE_LIMIT`, 10,000), the one limit of the objective's automaton:
above it the check reports E052 (`agclc check|dfa|compile --state-limit N` raises it).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from agcl_dsl.checks import MODEL_PASSES, PASSES, ModelPass, Pass
from agcl_dsl.checks.context import Context
from agcl_dsl.checks.objective import objective_dfa
from agcl_dsl.diagnostics import AgclError, Diagnostic, with_fallback_hint
from agcl_dsl.lower import lower
from agcl_dsl.ltlf.construct import DEFAULT_STATE_LIMIT
from agcl_dsl.ltlf.dfa import DFA
from agcl_dsl.model import CompiledObjective, Model
from agcl_dsl.parser import MAX_NESTING, parse_document
from agcl_dsl.source import Span


@dataclass(frozen=True, slots=True)
class CheckResult:
    model: Model | None  # None when there is any error
    diagnostics: tuple[Diagnostic, ...]  # errors and warnings, in source order

    @property
    def errors(self) -> tuple[Diagnostic, ...]:
        return tuple(d for d in self.diagnostics if d.severity == "error")

    @property
    def ok(self) -> bool:
        return not self.errors

    @property
    def dfa(self) -> DFA | None:
        """The objective's minimal DFA (`Model.dfa`), None when there is any error."""
        return self.model.dfa if self.model is not None else None


def check_source(
    text: str,
    filename: str,
    *,
    passes: tuple[Pass, ...] = PASSES,
    model_passes: tuple[ModelPass, ...] = MODEL_PASSES,
    state_limit: int = DEFAULT_STATE_LIMIT,
) -> CheckResult:
    return _check(text, text.encode("utf-8"), filename, passes, model_passes, state_limit)


def check_file(
    path: str | Path,
    *,
    passes: tuple[Pass, ...] = PASSES,
    model_passes: tuple[ModelPass, ...] = MODEL_PASSES,
    state_limit: int = DEFAULT_STATE_LIMIT,
) -> CheckResult:
    filename = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as e:
        unreadable = Diagnostic("E008", "error", f"cannot read {filename}: {e.strerror}", None)
        return CheckResult(None, (unreadable,))
    return check_bytes(data, filename, passes=passes, model_passes=model_passes, state_limit=state_limit)


def check_bytes(
    data: bytes,
    filename: str,
    *,
    passes: tuple[Pass, ...] = PASSES,
    model_passes: tuple[ModelPass, ...] = MODEL_PASSES,
    state_limit: int = DEFAULT_STATE_LIMIT,
) -> CheckResult:
    """A file's contents: decoded as UTF-8 (a leading BOM is dropped), then checked."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        return CheckResult(None, (_not_utf8(data, e, filename),))
    return _check(text.removeprefix("\ufeff"), data, filename, passes, model_passes, state_limit)


def read_source(path: str | Path) -> str:
    """A file's text as the checks read it (UTF-8, BOM dropped, no newline translation); AgclError with
    E008 (unreadable) or E004 (not UTF-8)."""
    filename = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as e:
        raise AgclError(
            [Diagnostic("E008", "error", f"cannot read {filename}: {e.strerror}", None)]
        ) from None
    try:
        return data.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as e:
        raise AgclError([_not_utf8(data, e, filename)]) from None


def load_model(path: str | Path, state_limit: int = DEFAULT_STATE_LIMIT) -> Model:
    result = check_file(path, state_limit=state_limit)
    if result.model is None:
        raise AgclError(result.errors)
    return result.model


def _check(
    text: str,
    data: bytes,
    filename: str,
    passes: tuple[Pass, ...],
    model_passes: tuple[ModelPass, ...],
    state_limit: int,
) -> CheckResult:
    try:
        doc, diagnostics = parse_document(text, filename)
        model = None
        if doc is not None:
            ctx = Context.of(doc)
            for run in passes:
                diagnostics.extend(run(ctx))
            if not _has_error(diagnostics):
                model = lower(ctx, data)
                dfa, too_large = objective_dfa(model, state_limit)
                if too_large is not None:
                    diagnostics.append(too_large)
                if dfa is not None:
                    compiled = CompiledObjective(model.objective, dfa.atoms, dfa)
                    model = dataclasses.replace(model, compiled_objective=compiled)
                for run_model in model_passes:
                    diagnostics.extend(run_model(model))
                if _has_error(diagnostics):
                    model = None
    except RecursionError:
        too_deep = Diagnostic(
            "E007", "error", f"the file nests more than {MAX_NESTING} levels deep", Span(filename, 1, 1, 1, 1)
        )
        return CheckResult(None, (too_deep,))
    return CheckResult(model, tuple(sorted(map(with_fallback_hint, diagnostics), key=_position)))


def _has_error(diagnostics: list[Diagnostic]) -> bool:
    return any(d.severity == "error" for d in diagnostics)


def _position(d: Diagnostic) -> tuple[int, int]:
    return (d.span.line, d.span.col) if d.span is not None else (0, 0)


def _not_utf8(data: bytes, e: UnicodeDecodeError, filename: str) -> Diagnostic:
    line = data.count(b"\n", 0, e.start) + 1
    col = e.start - (data.rfind(b"\n", 0, e.start) + 1) + 1
    return Diagnostic(
        "E004",
        "error",
        f"the file is not valid UTF-8 (byte 0x{data[e.start]:02x} at offset {e.start})",
        Span(filename, line, col, line, col + 1),
        ("save the file as UTF-8",),
    )
