"""`agcl bench turtlebot` and `agcl bench panda`: every method of the two experiments runs on its plan.

A tiny budget (300 interactions, 2 sub-envs, a small network through `--set`) checks that each method starts
on the robot worlds and returns a well-formed result, not that anything learns
(docs/results-2026-12-16.md, "Robotics domains"). Compiling the experiments' curricula takes most of the
time, so the test is marked slow."""

from __future__ import annotations

import json

import pytest

from agcl.bench.experiment import load_experiment
from agcl.bench.runner import result_from_json
from agcl.cli import main
from runtime.baselines import MethodResult

GRIDWORLD_METHODS = load_experiment("gridworld").methods
NOT_ON = {  # the gridworld's methods a robot experiment leaves out, and why (the experiment files say it too)
    "turtlebot": {"agcl-auto", "self-play"},  # no cost model for the world; self-play refuses action repeat
    "panda": {"agcl-auto"},  # no cost model for the world
}
BUDGET = 300
SMALL = ("num_envs=2", "learning_starts=50", "batch_size=16", "hidden=16,16")


@pytest.mark.slow
@pytest.mark.parametrize("name", ["turtlebot", "panda"])
def test_every_method_runs_on_its_plan_and_returns_a_well_formed_result(name, tmp_path):
    exp = load_experiment(name)
    methods = tuple(m for m in GRIDWORLD_METHODS if m not in NOT_ON[name])
    assert exp.methods == methods
    out = tmp_path / name
    options = [arg for option in SMALL for arg in ("--set", option)]
    argv = ["bench", name, "--seeds", "1", "--budget", str(BUDGET), "--workers", "1", *options]
    assert main([*argv, "--out", str(out)]) == 0
    doc = json.loads((out / "results.json").read_text())
    runs = {run["method"]: run for run in doc["runs"]}
    assert sorted(runs) == sorted(methods)
    for method in methods:
        stored = json.loads((out / "runs" / name / method / "seed-0" / "result.json").read_text())
        result = result_from_json(stored["result"])
        assert isinstance(result, MethodResult) and (result.method, result.seed) == (method, 0)
        assert result.budget == BUDGET and 0 < result.time_to_threshold <= BUDGET + 1  # 2 sub-envs: 1 over
        assert result.source_interactions + result.target_interactions == result.time_to_threshold
        assert 0.0 <= result.final_success <= 1.0 and result.curve
        assert all(a < b for (a, _), (b, _) in zip(result.curve, result.curve[1:], strict=False))
