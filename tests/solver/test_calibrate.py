"""`agclc calibrate` (solver.calibrate): reads a tiny `agcl bench` folder and an `agcl run` folder written
here, fits, writes the model with what it was fitted on; refuses a folder with no runs (E108, exit 2)."""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import pytest

from solver.calibrate import CalibrationError, calibrate, km_median, read_runs
from solver.cli import main
from solver.total_cost import load_model

COMMIT = "0123456789abcdef0123456789abcdef01234567"


def _initial(side: int, trees: int, table: int = 0) -> dict[str, float]:
    return {
        "world_size.width": float(side),
        "world_size.height": float(side),
        "trees.env": float(trees),
        "trees.inv": 0.0,
        "crafting_table.env": float(table),
    }


PLAN = {  # the parts of plan.json calibrate reads
    "version": "agcl-plan/1",
    "environment": {"id": "agcl/Crafting-v0", "settings": {}, "events_per_step": 1},
    "dfa": {
        "accepting": [2],
        "initial": 0,
        "num_states": 3,
        "edges": [{"src": 0, "dst": 0}, {"src": 0, "dst": 1}, {"src": 1, "dst": 2}, {"src": 2, "dst": 2}],
    },
    "curriculum": {
        "vertices": [
            {"id": "n1", "initial": _initial(7, 1), "dfa_node": 1, "is_target": False},
            {"id": "n2", "initial": _initial(9, 2, 1), "dfa_node": 2, "is_target": False},
            {"id": "target", "initial": _initial(12, 4, 1), "dfa_node": 2, "is_target": True},
        ],
        "edges": [
            {"src": "n1", "dst": "n2", "jump": 0.1, "beta": 1.0},
            {"src": "n2", "dst": "target", "jump": 0.08, "beta": 1.0},
        ],
    },
    "solver": {"backend": "min-plus"},
}


def _platform() -> dict:
    return {"source_commit": COMMIT, "versions": {"agcl": "0.1.0"}}


def _bench_result(method: str, seed: int, sha: str, tasks: dict[str, tuple[int, bool]], total: int, ok: bool):
    sources = sum(v for k, (v, _) in tasks.items() if k != "target")
    details = {"tasks": {k: {"interactions": v, "reached": r} for k, (v, r) in tasks.items()}}
    return {
        "schema": "agcl-bench-run/1",
        "task": "toy",
        "method": method,
        "seed": seed,
        "plan": "plans/toy/graph-smooth.json",
        "plan_sha256": sha,
        "platform": _platform(),
        "result": {
            "reached": ok,
            "time_to_threshold": total,
            "source_interactions": sources,
            "details": details if method.startswith("agcl-") else {},
        },
    }


def write_bench(root: Path, plan_doc: dict | None = None) -> Path:
    plan = root / "plans" / "toy" / "graph-smooth.json"
    plan.parent.mkdir(parents=True)
    plan.write_text(json.dumps(PLAN if plan_doc is None else plan_doc), encoding="utf-8")
    sha = hashlib.sha256(plan.read_bytes()).hexdigest()
    runs = {
        ("agcl-graph", 0): ({"n1": (2000, True), "n2": (8000, True), "target": (9000, True)}, 19000, True),
        ("agcl-graph", 1): ({"n1": (2500, True), "n2": (16000, False), "target": (30000, True)}, 48500, True),
        ("agcl-graph", 2): ({"n1": (1800, True), "n2": (7000, True), "target": (12000, True)}, 20800, True),
        ("scratch", 0): ({"target": (30000, True)}, 30000, True),
        ("scratch", 1): ({"target": (40000, True)}, 40000, True),
        ("scratch", 2): ({"target": (300000, False)}, 300000, False),
        ("gsrs", 0): ({"target": (20000, True)}, 20000, True),
        ("gsrs", 1): ({"target": (25000, True)}, 25000, True),
    }
    for (method, seed), (tasks, total, ok) in runs.items():
        d = root / "runs" / "toy" / method / f"seed-{seed}"
        d.mkdir(parents=True)
        (d / "result.json").write_text(json.dumps(_bench_result(method, seed, sha, tasks, total, ok)))
    (root / "runs" / "toy" / "gsrs" / "seed-2").mkdir()  # still running: no result.json
    return root


def write_run(folder: Path) -> Path:
    folder.mkdir(parents=True)
    (folder / "plan.json").write_text(json.dumps(PLAN), encoding="utf-8")
    sha = hashlib.sha256((folder / "plan.json").read_bytes()).hexdigest()
    rows = [
        {"vertex_id": "n1", "is_target": False, "interactions": 2200, "reached_threshold": True},
        {"vertex_id": "n2", "is_target": False, "interactions": 9000, "reached_threshold": True},
        {"vertex_id": "target", "is_target": True, "interactions": 10000, "reached_threshold": True},
    ]
    doc = {
        "schema": "agcl-results/1",
        "plan": {"task_name": "toy2", "kind": "graph", "plan_sha256": sha},
        "tasks": rows,
        "curriculum_interactions": 11200,
        "target": {"reached": True, "time_to_threshold": 21200, "target_interactions": 10000},
        "platform": _platform(),
    }
    (folder / "results.json").write_text(json.dumps(doc), encoding="utf-8")
    return folder


def test_calibrate_fits_a_bench_folder_and_writes_what_it_was_fitted_on(tmp_path, capsys):
    bench = write_bench(tmp_path / "bench")
    out = tmp_path / "m" / "cost_model.json"
    assert main(["calibrate", str(bench), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "toy/agcl-graph: 3 runs" in printed and "1 unfinished runs (no result.json) skipped" in printed
    assert "leave-one-task-out: not computed (one task in the data)" in printed
    model = load_model(out)
    fit = model.fit
    assert fit["dirs"] == [str(bench)]
    assert fit["runs"] == {"toy/agcl-graph": 3, "toy/gsrs": 2, "toy/scratch": 3}
    assert fit["records"]["toy/agcl-graph/source"] == 6 and fit["source_commits"] == [COMMIT]
    assert fit["agcl_versions"] == ["0.1.0"] and fit["unfinished_runs_skipped"] == 1
    s, src = model.parts["scratch"], model.parts["source"]
    assert (s.records, s.censored) == (3, 1)  # the censored scratch run enters as "more than", counted
    assert (src.records, src.unreached) == (6, 1)  # a source is what it spent
    assert s.coef[0] + s.coef[2] * 5 > math.log(math.sqrt(30000 * 40000))  # above the two that reached
    t = model.parts["transfer"]
    own = [9000, 48500 - 18500, 12000]  # time to threshold less the sources'
    assert t.coef[0] + t.coef[2] * 0.08 == pytest.approx(
        sum(math.log(v) for v in own) / 3 - (s.coef[0] + s.coef[2] * 5 - 2 * s.coef[3]), abs=1e-6
    )
    assert set(model.methods) == {"gsrs"}
    (check,) = [c for c in fit["quality"]["checks"] if c["method"] == "scratch"]
    assert check["measured_km_median"] == 40000 and check["reached"] == 2


def test_calibrate_reads_agcl_run_folders_and_leaves_one_task_out(tmp_path):
    bench = write_bench(tmp_path / "bench")
    run = write_run(tmp_path / "run")
    model, reading = calibrate([bench, run])
    assert model.fit["runs"]["toy2/agcl-graph"] == 1
    loto = model.fit["quality"]["leave_one_task_out"]
    assert loto["tasks"] == ["toy", "toy2"]
    # toy2 has no scratch runs of its own, but toy's scratch part predicts its target after transfer
    assert set(loto["rms_log_error"]) >= {"source", "transfer"}


def test_a_folder_with_no_runs_is_e108_exit_2(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["calibrate", str(empty), "-o", str(tmp_path / "m.json")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error[E108]: {empty}: holds no finished runs")
    assert not (tmp_path / "m.json").exists()
    running = tmp_path / "running" / "runs" / "toy" / "scratch" / "seed-0"
    running.mkdir(parents=True)  # a bench folder whose only run has not finished
    assert main(["calibrate", str(tmp_path / "running")]) == 2
    assert "holds no finished runs" in capsys.readouterr().err


def test_a_plan_that_is_not_the_one_that_ran_is_refused(tmp_path):
    bench = write_bench(tmp_path / "bench")
    (bench / "plans" / "toy" / "graph-smooth.json").write_text(json.dumps({**PLAN, "seed": 9}))
    with pytest.raises(CalibrationError, match="is not the one it ran") as e:
        read_runs([bench])
    assert e.value.code == "E108"


def _training(budget: int, **options: int) -> dict:
    return {
        "algorithm": "dqn",
        "budget": budget,
        "seeds": 5,
        "source_budget": None,
        "options": options,
        "threshold": {"metric": "success", "value": 0.8, "window": 40},
    }


def test_runs_with_different_learner_settings_are_refused_and_budgets_may_differ(tmp_path):
    a = write_bench(tmp_path / "a", {**PLAN, "training": _training(1_600_000)})
    b = write_bench(tmp_path / "b", {**PLAN, "training": _training(2_000_000)})  # only the budget differs
    assert len(read_runs([a, b]).runs) == 16
    c = write_bench(tmp_path / "c", {**PLAN, "training": _training(1_600_000, interactions_per_update=4)})
    with pytest.raises(CalibrationError, match="different learner settings") as e:
        read_runs([a, c])
    assert e.value.code == "E108" and "interactions_per_update" in str(e.value)
    assert main(["calibrate", str(a), str(c), "-o", str(tmp_path / "m.json")]) == 2
    assert not (tmp_path / "m.json").exists()


def test_km_median():
    assert km_median([(10, True), (20, True), (30, True)]) == 20
    assert km_median([(10, True), (20, True), (30, True), (40, True)]) == 20  # the lower middle
    assert km_median([(10, True), (300, False), (300, False)]) is None
    # censored above the median do not move it; one below does
    assert km_median([(5, True), (6, True), (7, True), (100, False), (100, False)]) == 7
    assert km_median([(5, False), (6, True), (7, True), (8, True)]) == 7
