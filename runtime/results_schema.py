"""results.json's JSON Schema, generated from `runtime.results_model` (never by hand), and a validator.

`python -m runtime.results_schema` prints it; the shipped copy `runtime/schema/results.schema.json` (package
data, for users and tools: `results_schema()` reads it as installed) is that output, regenerated with
`make schema` (a test asserts the file is current). `agcl run` does not need it: `runtime.results_io` checks
documents with the same walker that makes this schema. `validate_schema` checks JSON data against a schema
with jsonschema (`typedjson.strict_validator`), for tools and for the tests that hold the schema and the
reader together.
"""

from __future__ import annotations

import json
import sys
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from agcl_dsl import typedjson
from runtime.results_io import ResultsError
from runtime.results_model import RESULTS_VERSION, Results

SCHEMA_FILE = Path(__file__).parent / "schema" / "results.schema.json"


def generated_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of results.json at RESULTS_VERSION, from the models."""
    return typedjson.json_schema(
        Results,
        **{"$id": f"https://agcl.dev/schema/results-{RESULTS_VERSION.rsplit('/', 1)[1]}.json"},
        title=f"AGCL run results (agcl run DIR/results.json, {RESULTS_VERSION})",
    )


def schema_text() -> str:
    """The schema as the shipped file holds it."""
    return typedjson.schema_text(generated_schema())


@cache
def results_schema() -> dict[str, Any]:
    """The shipped schema file, as the installed package holds it."""
    return json.loads(resources.files("runtime").joinpath("schema/results.schema.json").read_text("utf-8"))


def validate_schema(data: Any, schema: dict[str, Any] | None = None) -> None:
    """Raise ResultsError at the failing JSON path when `data` does not match `schema` (the shipped one)."""
    found = typedjson.first_violation(results_schema() if schema is None else schema, data)
    if found is not None:
        raise ResultsError(*found)


if __name__ == "__main__":
    sys.stdout.write(schema_text())
