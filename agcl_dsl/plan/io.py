"""plan.json on disk: canonical bytes out, strictly checked plans in.

`plan_text` is canonical JSON (sorted keys, two-space indent, shortest round-trip floats), so the same input
and seed give the same bytes; `dump_plan` checks the plan's integrity and writes it with
`agcl_dsl.files.write_atomic` (atomically, a new file with the umask's mode). `load_plan` reads with the one
reader of documents (`agcl_dsl.documents`, shared with results.json), checks the version (E204), decodes
with the models' strict types and bounds (`agcl_dsl.typedjson`; E203), then `check_integrity` (E203), and
raises `PlanError` naming the file and the failing JSON path (E201 unreadable, E202 not JSON or nested too
deeply; an object that writes a key twice is E203 at its path).
Both directions are the one generic walker over the models' type hints; nothing here names a field but
`version`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from agcl_dsl import typedjson
from agcl_dsl.documents import DocumentKind, read_document
from agcl_dsl.files import write_atomic
from agcl_dsl.plan.integrity import PlanError, check_integrity
from agcl_dsl.plan.models import PLAN_VERSION, Plan


def plan_to_json(plan: Plan) -> dict[str, Any]:
    """The plan as JSON data (the form `dump_plan` writes and the schema describes)."""
    return typedjson.encode(plan)


def plan_from_json(data: Any) -> Plan:
    """The plan of JSON data: the version, then the models' types and bounds, then `check_integrity`."""
    if isinstance(data, dict) and isinstance(data.get("version"), str) and data["version"] != PLAN_VERSION:
        raise PlanError(
            f"unsupported plan version {data['version']!r} (expected {PLAN_VERSION!r})",
            "$.version",
            code="E204",
        )
    try:
        plan = typedjson.decode(Plan, data)
    except typedjson.ShapeError as e:
        raise PlanError(e.message, e.path) from None
    check_integrity(plan)
    return plan


def plan_text(plan: Plan) -> str:
    """Canonical JSON: sorted keys, two-space indent, shortest round-trip floats, newline at the end."""
    data = plan_to_json(plan)
    return json.dumps(data, sort_keys=True, indent=2, ensure_ascii=False, allow_nan=False) + "\n"


def dump_plan(plan: Plan, path: Path) -> None:
    """Check the plan's integrity, then write it atomically (a new file gets the umask's mode, an old one
    keeps its)."""
    check_integrity(plan)
    write_atomic(path, plan_text(plan))


PLAN: DocumentKind[Plan] = DocumentKind(
    "the plan", "a plan", plan_from_json, PlanError, unreadable_code="E201", not_json_code="E202"
)


def load_plan(path: Path) -> Plan:
    """Read, check and build a plan; PlanError names the file and the failing JSON path."""
    return read_document(path, PLAN)
