"""Plans for the runtime tests, compiled from the examples (never typed in), cached per test session."""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path
from typing import Any

from agcl_dsl.plan import Plan

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@cache
def compiled_plan(name: str) -> Plan:
    from solver.compile import compile_path

    return compile_path(EXAMPLES / f"{name}.agcl", seed=0)


def write_plan(name: str, path: Path) -> Path:
    from agcl_dsl.plan import dump_plan

    dump_plan(compiled_plan(name), path)
    return path


def write_plan_with_options(name: str, path: Path, options: dict[str, Any]) -> Path:
    """The compiled plan with small training options in place of the compiler's (fast end-to-end runs)."""
    write_plan(name, path)
    data = json.loads(path.read_text())
    data["training"]["options"] = options
    path.write_text(json.dumps(data))
    return path
