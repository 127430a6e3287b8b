"""Plans for the runtime tests, compiled from the examples (never typed in), cached per test session."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from solver.plan import Plan

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@cache
def compiled_plan(name: str) -> Plan:
    from solver.compile import compile_path

    return compile_path(EXAMPLES / f"{name}.agcl", seed=0)


def write_plan(name: str, path: Path) -> Path:
    from solver.plan import dump_plan

    dump_plan(compiled_plan(name), path)
    return path
