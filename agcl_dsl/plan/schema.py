"""The plan's JSON Schema, generated from the models (never written by hand), and a validator for it.

`python -m agcl_dsl.plan.schema` prints it; the shipped copy `agcl_dsl/plan/plan.schema.json` (for users and
tools) is that output, regenerated with `make schema` (a test asserts the file is current). `agcl run` does
not need it: `agcl_dsl.plan.io` checks plans with the same walker that makes this schema. `validate_schema`
checks JSON data against it with jsonschema (`typedjson.strict_validator`), for tools and for the tests that
hold the schema and the loader together.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from agcl_dsl import typedjson
from agcl_dsl.plan.integrity import PlanError
from agcl_dsl.plan.models import PLAN_VERSION, Plan

SCHEMA_FILE = Path(__file__).with_name("plan.schema.json")


def plan_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of plan.json at PLAN_VERSION."""
    return typedjson.json_schema(
        Plan,
        **{"$id": f"https://agcl.dev/schema/plan/{PLAN_VERSION.rsplit('/', 1)[1]}"},
        title=f"AGCL plan ({PLAN_VERSION})",
    )


def schema_text() -> str:
    """The schema as the shipped file holds it."""
    return typedjson.schema_text(plan_schema())


def validate_schema(data: Any) -> None:
    """Raise PlanError at the failing JSON path when `data` does not match the generated plan schema."""
    found = typedjson.first_violation(plan_schema(), data)
    if found is not None:
        raise PlanError(*found)


if __name__ == "__main__":
    sys.stdout.write(schema_text())
