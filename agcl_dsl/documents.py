"""Reading a typed JSON document from disk strictly: the one reader of plan.json and results.json.

`read_document(path, kind)` reads the file as UTF-8, parses it with `agcl_dsl.typedjson.loads` (which refuses
an object that writes a key twice), decodes the data with the kind's `decode` (its version check, the models'
strict types and bounds, its own checks), and raises the kind's error, located in the file, at the first
thing that is wrong: unreadable (`unreadable_code`), not JSON or not JSON a reader can take (nested too
deeply, an integer of more digits than Python converts: `not_json_code`), a key written twice (the error's
own code, at the object's JSON path), or whatever `decode` raises. The kinds are `agcl_dsl.plan.io.PLAN`
and `runtime.results_io.RESULTS`.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Generic, Protocol, TypeVar

from agcl_dsl import typedjson
from agcl_dsl.diagnostics import UserError

T = TypeVar("T")


class DocumentError(Protocol):
    """The error class of a kind of document: a `UserError` made from a message and a JSON path."""

    def __call__(self, message: str, path: str = "$", *, code: str | None = None) -> UserError: ...


@dataclass(frozen=True, slots=True)
class DocumentKind(Generic[T]):
    what: str  # what the messages call the document ("the plan")
    noun: str  # one of them ("a plan")
    decode: Callable[[Any], T]  # JSON data → the document (raises `error` at a JSON path)
    error: type[UserError]  # raised for every fault, called as `error(message, json_path, code=...)`
    unreadable_code: str | None = None  # None: the error's own code
    not_json_code: str | None = None


def read_document(path: str | Path, kind: DocumentKind[T]) -> T:
    """Read, parse, decode and check the document at `path` (module docstring); `kind.error` names the file
    and the failing JSON path."""
    fail: DocumentError = kind.error  # type: ignore[assignment]
    try:
        try:
            text = Path(path).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as e:
            raise fail(f"cannot read {kind.what} ({e})", "", code=kind.unreadable_code) from None
        try:
            data = typedjson.loads(text)
        except typedjson.ShapeError as e:  # a key written twice (a ValueError: before the clauses below)
            raise fail(e.message, e.path) from None
        except json.JSONDecodeError as e:
            message = f"not JSON: {e.msg} at line {e.lineno} column {e.colno}"
            raise fail(message, "", code=kind.not_json_code) from None
        except RecursionError:
            raise fail(f"nested too deeply to be {kind.noun}", "", code=kind.not_json_code) from None
        except ValueError as e:  # an integer of more digits than Python converts
            raise fail(f"not JSON that can be read: {e}", "", code=kind.not_json_code) from None
        return kind.decode(data)
    except kind.error as e:
        e.at(path)
        raise
