"""The layers, from the bottom: agcl_dsl (the language and the plan contract), the solver and the runtime
beside each other, and agcl (the tool: `agcl bench` drives the compiler and the runtime) above both. No
module under runtime/ imports the solver or agcl (the plan contract is agcl_dsl.plan), no module under
solver/ imports the runtime or agcl (the crafting world's geometry and buildability are agcl_dsl.layout's),
and agcl_dsl imports none of them. A static scan of every import statement in every file, so a new module
cannot slip by; and runs in a fresh interpreter (a compile, a run's command), so no import made at run time
(inside a function, through a catalogue entry) can either."""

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


def test_the_runtime_never_imports_the_solver_or_the_tool():
    assert _crossings("runtime", ("solver", "agcl")) == set()


def test_the_solver_never_imports_the_runtime_or_the_tool():
    assert _crossings("solver", ("runtime", "agcl", "gymnasium")) == set()


def test_the_scan_sees_the_tool_above_both():
    """agcl/ imports both layers below it (so the scan of its imports is not vacuous)."""
    below = {module.split(".")[0] for _, module in _crossings("agcl", ("solver", "runtime"))}
    assert below == {"solver", "runtime"}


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
    assert not loaded & {"runtime", "gymnasium", "agcl"}


def test_the_probe_sees_the_runtime_when_it_is_imported():
    """The check above can fail: building a crafting world through the runtime loads both."""
    assert {"runtime", "gymnasium"} <= _loaded_after("import runtime.envs")


@pytest.mark.parametrize("other", ["solver", "runtime", "agcl"])
def test_agcl_dsl_imports_no_layer_above_it(other):
    assert _crossings("agcl_dsl", (other,)) == set()


RUN = """import argparse
from runtime.cli import add_commands
parser = argparse.ArgumentParser()
parser.add_argument("--debug", action="store_true")
add_commands(parser.add_subparsers(dest="command"))
args = parser.parse_args(["run", {plan!r}, "--out", {out!r}, "--budget", "2000", "--workers", "1"])
assert args.run(args) == 0"""


def test_a_run_of_the_runtime_imports_neither_the_solver_nor_the_tool(tmp_path):
    """`agcl run`'s handler, added to a parser of its own (runtime.cli.add_commands, no `agcl` command around
    it), trains a plan to the end without loading the solver or agcl."""
    from tests.runtime.compiled import write_plan_with_options

    options = {"learning_starts": 300, "batch_size": 32, "hidden": "16,16", "num_envs": 8}
    plan = write_plan_with_options("tree_and_rock", tmp_path / "plan.json", options)
    loaded = _loaded_after(RUN.format(plan=str(plan), out=str(tmp_path / "out")))
    assert "runtime" in loaded and (tmp_path / "out" / "results.json").is_file()
    assert not loaded & {"solver", "agcl"}
