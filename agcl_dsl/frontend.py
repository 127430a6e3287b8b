"""The front end's entry points: `.agcl` text or file → `CheckResult` (a `Model` and/or diagnostics).

check_source(text, filename)  parse, build, run the check passes, lower, run the model passes
check_file(path)              the same from a file's bytes (UTF-8, with a diagnostic when it is not)
load_model(path)              the Model, or AgclError carrying every error diagnostic
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from agcl_dsl.checks import MODEL_PASSES, PASSES, ModelPass, Pass
from agcl_dsl.checks.context import Context
from agcl_dsl.checks.lower import lower
from agcl_dsl.diagnostics import AgclError, Diagnostic
from agcl_dsl.model import Model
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


def check_source(
    text: str,
    filename: str,
    *,
    passes: tuple[Pass, ...] = PASSES,
    model_passes: tuple[ModelPass, ...] = MODEL_PASSES,
) -> CheckResult:
    return _check(text, text.encode("utf-8"), filename, passes, model_passes)


def check_file(
    path: str | Path,
    *,
    passes: tuple[Pass, ...] = PASSES,
    model_passes: tuple[ModelPass, ...] = MODEL_PASSES,
) -> CheckResult:
    filename = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as e:
        unreadable = Diagnostic("E008", "error", f"cannot read {filename}: {e.strerror}", None)
        return CheckResult(None, (unreadable,))
    return check_bytes(data, filename, passes=passes, model_passes=model_passes)


def check_bytes(
    data: bytes,
    filename: str,
    *,
    passes: tuple[Pass, ...] = PASSES,
    model_passes: tuple[ModelPass, ...] = MODEL_PASSES,
) -> CheckResult:
    """A file's contents: decoded as UTF-8 (a leading BOM is dropped), then checked."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        return CheckResult(None, (_not_utf8(data, e, filename),))
    return _check(text.removeprefix("\ufeff"), data, filename, passes, model_passes)


def load_model(path: str | Path) -> Model:
    result = check_file(path)
    if result.model is None:
        raise AgclError(result.errors)
    return result.model


def _check(
    text: str, data: bytes, filename: str, passes: tuple[Pass, ...], model_passes: tuple[ModelPass, ...]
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
                for run_model in model_passes:
                    diagnostics.extend(run_model(model))
                if _has_error(diagnostics):
                    model = None
    except RecursionError:
        too_deep = Diagnostic(
            "E007", "error", f"the file nests more than {MAX_NESTING} levels deep", Span(filename, 1, 1, 1, 1)
        )
        return CheckResult(None, (too_deep,))
    return CheckResult(model, tuple(sorted(diagnostics, key=_position)))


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
