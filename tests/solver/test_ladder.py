"""The difficulty ladder (examples/ladder/): every rung checks clean and compiles to buildable tasks that grow
towards its target; the ordered chain's out-of-order events are DFA dead ends; the recipe setting is read."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from agcl_dsl.frontend import check_file
from solver.buildability import unrealisable
from solver.compile import compile_model

ROOT = Path(__file__).resolve().parents[2]
LADDER = sorted((ROOT / "examples" / "ladder").glob("*.agcl"))
RUNGS = {12: 150, 20: 250, 28: 350, 36: 450}  # side → max_steps (12.5 × side)


def test_the_rungs_and_shapes_are_there():
    names = {p.stem for p in LADDER}
    assert {f"pogo_{n}" for n in RUNGS} | {"pogo_chain", "pogo_sparse"} <= names


@pytest.mark.parametrize("path", LADDER, ids=lambda p: p.stem)
def test_rung_checks_and_compiles_to_buildable_growing_tasks(path: Path):
    result = check_file(path)
    assert result.diagnostics == ()
    model = result.model
    c = compile_model(model, backend="highs")
    # W103, the total-cost model's verdict, depends on the fitted model: tests/solver/test_explain.py
    assert [w for w in c.warnings if w.code != "W103"] == []
    target = dict(model.target.initial)
    side = target["world_size.width"]
    for v in c.plan.curriculum.vertices:
        assert unrealisable(model, dict(v.initial)) is None, v.id
    for e in c.plan.curriculum.edges:  # worlds never shrink along an edge
        a = dict(next(v.initial for v in c.plan.curriculum.vertices if v.id == e.src))
        b = dict(next(v.initial for v in c.plan.curriculum.vertices if v.id == e.dst))
        assert a["world_size.width"] <= b["world_size.width"]
    if path.stem.removeprefix("pogo_").isdigit():
        n = int(path.stem.removeprefix("pogo_"))
        assert side == n and model.environment.settings_dict()["max_steps"] == RUNGS[n]
        assert model.param("world_size.width").lo == 6 and model.param("world_size.width").hi == n


def test_chain_dead_ends_on_out_of_order_events():
    model = check_file(ROOT / "examples" / "ladder" / "pogo_chain.agcl").model
    assert model.environment.settings_dict()["recipe.trees"] == 3
    c = compile_model(model, backend="highs")
    dfa = c.dfa
    (path,) = c.instance.paths
    assert path.events == ("tree", "rock", "tree", "rock", "tree", "rock", "pogo")
    from agcl_dsl.ltlf.letters import possible_letters

    letters = possible_letters(dfa.atoms, 1)
    # from each node of the path, the event of another step leads where acceptance is unreachable
    reach: dict[int, bool] = {}

    def accepting_reachable(node: int, seen: frozenset = frozenset()) -> bool:
        if node in dfa.accepting:
            return True
        if node in seen:
            return False
        if node not in reach:
            reach[node] = any(accepting_reachable(dfa.step(node, a), seen | {node}) for a in letters)
        return reach[node]

    for node, want in zip(path.nodes, path.events, strict=False):
        for other in ("tree", "rock", "pogo"):
            if other != want:
                assert not accepting_reachable(dfa.step(node, frozenset({other}))), (node, other)


@pytest.mark.slow
@pytest.mark.parametrize("path", LADDER, ids=lambda p: p.stem)
def test_agcl_run_accepts_the_plan(path: Path, tmp_path: Path):
    plan = tmp_path / "plan.json"
    env = {"PYTHONPATH": str(ROOT)}
    subprocess.run(
        [sys.executable, "-m", "solver.cli", "compile", str(path), "-o", str(plan), "--backend", "highs"],
        check=True,
        env=env,
    )
    run = [sys.executable, "-m", "agcl.cli", "run", str(plan), "--out", str(tmp_path / "out")]
    subprocess.run([*run, "--budget", "2000", "--seed", "0", "--workers", "1"], check=True, env=env)
    assert (tmp_path / "out" / "results.json").exists()
