"""The layers: no module under runtime/ imports the solver (the plan contract is agcl_dsl.plan), no module
under solver/ imports the runtime (the crafting world's geometry and buildability are agcl_dsl.layout's), and
agcl_dsl imports neither. A static scan of every import statement in every file, so a new module cannot slip
by; and a compile run in a fresh interpreter, so no import made at run time (inside a function, through a
catalogue entry) can either. (`agcl bench` compiles through the `agclc compile` command;
tests/runtime/test_bench.py checks that building a benchmark's plans leaves the solver unimported.)"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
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


def test_the_solver_never_imports_the_runtime():
    assert _crossings("solver", ("runtime", "gymnasium")) == set()


def _loaded_after(code: str) -> set[str]:
    """The top-level packages in `sys.modules` after running `code` in a fresh interpreter."""
    probe = f"{code}\nimport sys\nprint(' '.join(sorted({{m.split('.')[0] for m in sys.modules}})))"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    return set(done.stdout.splitlines()[-1].split())


COMPILE = "from solver.cli import main\nassert main(['compile', {example!r}, '-o', {out!r}]) == 0"


@pytest.mark.parametrize("example", ["pogo_stick.agcl", "pogo_noisy.agcl"])
def test_agclc_compile_imports_neither_gymnasium_nor_the_runtime(tmp_path, example):
    """A crafting example: the compile asks the grid whether each task can be built (and, noisy, how small a
    world can be), the checks that imported runtime.envs and with it gymnasium."""
    out = tmp_path / "plan.json"
    loaded = _loaded_after(COMPILE.format(example=str(ROOT / "examples" / example), out=str(out)))
    assert out.is_file() and {"solver", "agcl_dsl", "numpy"} <= loaded  # the probe sees the compile's imports
    assert not loaded & {"runtime", "gymnasium"}


def test_the_probe_sees_the_runtime_when_it_is_imported():
    """The check above can fail: building a crafting world through the runtime loads both."""
    assert {"runtime", "gymnasium"} <= _loaded_after("import runtime.envs")


@pytest.mark.parametrize("other", ["solver", "runtime"])
def test_agcl_dsl_imports_neither_solver_nor_runtime(other):
    assert _crossings("agcl_dsl", (other,)) == set()
