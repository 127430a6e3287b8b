"""Start-up cost: `agclc check`, `fmt` and `dfa` never import cvxpy (nor scipy), and `compile` of a shipped
example does not either, chained ones (`tasks_per_node`) included (their graph curricula are solved by
`solver.subdag`; cvxpy is loaded only when a problem is handed to the cvxpy backend), nor PyBullet (loaded
only when a PyBullet env is built). Checked in a fresh interpreter with `python -X importtime`."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "pogo_stick.agcl"


def _imported(*argv: str) -> set[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "solver.cli", *argv],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    lines = [line for line in done.stderr.splitlines() if line.startswith("import time:")]
    assert lines, "no -X importtime output"
    return {line.rsplit("|", 1)[1].strip().split(".")[0] for line in lines}


@pytest.mark.parametrize("command", ["check", "fmt", "dfa"])
def test_front_end_commands_never_import_cvxpy(command):
    mods = _imported(command, str(EXAMPLE))
    assert "agcl_dsl" in mods  # the measurement sees the imports
    assert "cvxpy" not in mods and "scipy" not in mods


@pytest.mark.parametrize("example", [EXAMPLE, ROOT / "examples" / "ladder" / "pogo_20_k3.agcl"])
def test_compile_of_an_example_does_not_import_cvxpy(tmp_path, example):
    mods = _imported("compile", str(example), "-o", str(tmp_path / "plan.json"))
    assert "solver" in mods
    assert "cvxpy" not in mods
    # the crafting world's buildability check is agcl_dsl.layout's: no runtime, gymnasium nor PyBullet
    assert not mods & {"runtime", "gymnasium", "pybullet"}


def test_compile_of_a_pybullet_example_loads_no_physics_engine_either(tmp_path):
    """The check above can fail: building a PyBullet env does import it."""
    assert "pybullet" not in _imported(
        "compile", str(ROOT / "examples" / "panda.agcl"), "-o", str(tmp_path / "p")
    )
    code = "import sys; from runtime.envs import PandaPickPlaceEnv; print('pybullet' in sys.modules)"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True)
    assert done.stdout.split()[-1] == "True", done.stderr[-2000:]


def test_cvxpy_is_imported_when_its_backend_solves(tmp_path):
    """The check above can fail: the cvxpy backend on a MILP-only model does import it."""
    code = (
        "import sys; from solver.milp import LinearModel, solve; m = LinearModel(); x = m.binary();"
        " m.objective = {x: 1.0}; print(solve(m, 'cvxpy').status, 'cvxpy' in sys.modules)"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True)
    assert done.stdout.split() == ["optimal", "True"], done.stderr[-2000:]
