"""results.json on disk: the `Results` model as strict JSON out, strictly checked documents in.

`results_text` is what `agcl run` writes: sorted keys, two-space indent, strict JSON (`allow_nan=False`: a NaN
or infinity is a bug, a ValueError before anything is written). `check_results` holds a document the run built
to its models' types and bounds (a ShapeError, a ValueError, naming the JSON path: a bug too, exit 70).
`load_results` reads one back for tools and tests with the one reader of documents (`agcl_dsl.documents`,
shared with plan.json): the version, then the models' strict types and bounds (`agcl_dsl.typedjson`), raising
`ResultsError` (E304) naming the file and the failing JSON path. Both directions are the one generic walker
over `runtime.results_model`; nothing here names a field but `schema`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from agcl_dsl import typedjson
from agcl_dsl.diagnostics import UserError
from agcl_dsl.documents import DocumentKind, read_document
from runtime.results_model import RESULTS_VERSION, Results


class ResultsError(UserError):
    """A results.json that cannot be read, is not JSON, or does not match `Results` (`path`: where)."""

    default_code = "E304"

    def __init__(self, message: str, path: str = "$", *, code: str | None = None):
        super().__init__(message, code=code, path=path)


def results_to_json(results: Results) -> dict[str, Any]:
    """The document as JSON data (the form results.json holds and the schema describes)."""
    return typedjson.encode(results)


def results_text(results: Results) -> str:
    """results.json's text: sorted keys, two-space indent, newline at the end; ValueError on NaN/Infinity."""
    return json.dumps(results_to_json(results), indent=2, sort_keys=True, allow_nan=False) + "\n"


def check_results(results: Results) -> None:
    """Raise typedjson.ShapeError (a ValueError: `agcl run` exits 70) at the first value the models' types
    or bounds refuse (a NaN, a negative count, a success rate above 1): what `load_results` would refuse."""
    typedjson.decode(Results, results_to_json(results))


def results_from_json(data: Any) -> Results:
    """The document of JSON data: the version, then the models' types and bounds."""
    if isinstance(data, dict) and isinstance(data.get("schema"), str) and data["schema"] != RESULTS_VERSION:
        raise ResultsError(
            f"unsupported results version {data['schema']!r} (expected {RESULTS_VERSION!r})", "$.schema"
        )
    try:
        return typedjson.decode(Results, data)
    except typedjson.ShapeError as e:
        raise ResultsError(e.message, e.path) from None


RESULTS: DocumentKind[Results] = DocumentKind(
    "the results", "a results document", results_from_json, ResultsError
)


def load_results(path: Path) -> Results:
    """Read and check DIR/results.json; ResultsError names the file and the failing JSON path."""
    return read_document(path, RESULTS)
