"""The layers: no module under runtime/ imports the solver (the plan contract is agcl_dsl.plan), and agcl_dsl
imports neither. A static scan of every import statement in every file, so a new module cannot slip by.
(`agcl bench` compiles through the `agclc compile` command; tests/runtime/test_bench.py checks that building
a benchmark's plans leaves the solver unimported.)"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _imports(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module)  # `from solver import x` is caught by its package already
    return found


def _crossings(package: str, forbidden: tuple[str, ...]) -> set[tuple[str, str]]:
    out = set()
    for path in sorted((ROOT / package).rglob("*.py")):
        for module in _imports(path):
            if module.split(".")[0] in forbidden:
                out.add((path.relative_to(ROOT).as_posix(), module))
    return out


def test_the_scan_sees_imports():
    assert "agcl_dsl.plan" in _imports(ROOT / "runtime" / "executor.py")
    assert ("solver/compile.py", "agcl_dsl.plan") in _crossings("solver", ("agcl_dsl",))


def test_the_runtime_never_imports_the_solver():
    assert _crossings("runtime", ("solver",)) == set()


@pytest.mark.parametrize("other", ["solver", "runtime"])
def test_agcl_dsl_imports_neither_solver_nor_runtime(other):
    assert _crossings("agcl_dsl", (other,)) == set()
