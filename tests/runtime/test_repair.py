"""Repair instead of drop (runtime.repair, the executor): a source that missed its threshold is replaced by
the plan's easier task, retried from it, and the network handed on is the retry's or the replacement's; every
repair is paid, recorded in results.json and the summary, reproducible and resumable; with the option off
nothing changes. Budgets shared by prediction and the plateau minimum from it (runtime.schedule)."""

from __future__ import annotations

import dataclasses
import json
from functools import cache
from pathlib import Path

import pytest
import torch

import runtime.backends
from agcl_dsl.frontend import load_model
from agcl_dsl.overrides import with_overrides
from agcl_dsl.plan import Plan, dump_plan
from runtime.checkpoints import checkpoint_path
from runtime.dqn import DQNConfig
from runtime.executor import RunSettings, execute
from runtime.results import build_results, summary_table, write_all
from runtime.results_io import load_results
from runtime.results_model import RunInfo
from runtime.schedule import plateau_minimum, source_budgets, task_budgets
from runtime.train import TaskJob, train_task

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
TINY = DQNConfig(learning_starts=200, batch_size=32, hidden=(16, 16), num_envs=8)
REPAIR = dataclasses.replace(TINY, repair_failed_sources=True)
SOURCE_BUDGET = 512  # each source's (and so each repair task's) budget


@cache
def _plan(name: str, *items: str) -> Plan:
    from solver.compile import compile_model

    plan = compile_model(with_overrides(load_model(EXAMPLES / f"{name}.agcl"), items)).plan
    training = dataclasses.replace(plan.training, source_budget=SOURCE_BUDGET)
    return dataclasses.replace(plan, training=training)


def repair_plan() -> Plan:
    """tree_and_rock (stages [n1, n2], [n3], [target]), with the repairs the solver proposes."""
    return _plan("tree_and_rock", "repair_failed_sources = true")


def _scripted(
    monkeypatch, reached: dict[str, bool], jobs: dict[str, TaskJob], failed_success: float = 0.0
) -> None:
    """train_task as it is, but a task named in `reached` reports that it reached its threshold or missed it
    (on a plateau, with success `failed_success`); the others report what they did. Every job is recorded."""

    def scripted(job, progress=None):
        jobs[job.spec.vertex_id] = job
        outcome = train_task(job, progress)
        vid = job.spec.vertex_id
        if vid not in reached:
            return outcome
        ok = reached[vid]
        result = dataclasses.replace(
            outcome.result,
            reached_threshold=ok,
            threshold_interactions=outcome.result.interactions if ok else None,
            stop_reason="threshold" if ok else "plateau",
            final_success=1.0 if ok else failed_success,
        )
        return dataclasses.replace(outcome, result=result)

    monkeypatch.setattr(runtime.backends, "train_task", scripted)


ALL_REACH = {"n1": True, "n2": True, "n3": True}
SETTINGS = RunSettings(budget=8_000, seed=3, workers=1)


def _results(plan, run, config):
    info = RunInfo(
        seed=SETTINGS.seed, budget=SETTINGS.budget, scratch=False, executor="local", workers=1, resumed=()
    )
    return build_results(plan, "0" * 64, run.order, run.outcomes, info, config, 1.0, run.repairs)


def _same_network(a: dict, b: dict) -> bool:
    """Two network states (runtime.dqn.network_state) with the same shape and the same weights."""
    wa, wb = a["weights"], b["weights"]
    same_shape = (a["inputs"], a["hidden"], a["outputs"]) == (b["inputs"], b["hidden"], b["outputs"])
    return same_shape and wa.keys() == wb.keys() and all(torch.equal(wa[k], wb[k]) for k in wa)


def test_the_plan_proposes_a_replacement_for_every_source():
    plan = repair_plan()
    assert plan.curriculum.stages == (("n1", "n2"), ("n3",), ("target",))
    assert all(v.repairs for v in plan.curriculum.vertices if not v.is_target)


def test_a_failed_source_is_replaced_retried_and_the_retry_handed_on(tmp_path, monkeypatch):
    plan = repair_plan()
    jobs: dict[str, TaskJob] = {}
    _scripted(monkeypatch, {**ALL_REACH, "n3": False, "n3.repair1": True, "n3.retry1": True}, jobs)
    run = execute(plan, tmp_path, SETTINGS, REPAIR)
    assert run.order == (("n1", "n2"), ("n3", "n3.repair1", "n3.retry1"), ("target",))
    (record,) = run.repairs
    assert (record.vertex_id, record.attempt, record.kind) == (
        "n3",
        1,
        plan.curriculum.vertex("n3").repairs[0].kind,
    )
    assert record.reason.startswith("stopped on a plateau at ") and "success 0.00" in record.reason
    assert (record.replacement, record.replacement_reached) == ("n3.repair1", True)
    assert (record.retry, record.retry_reached, record.handed_on) == ("n3.retry1", True, "n3.retry1")
    # the replacement is n3's task in its own world, from n3's initial network, with n3's budget
    rep, n3 = jobs["n3.repair1"], jobs["n3"]
    assert rep.spec.initial == plan.curriculum.vertex("n3").repairs[0].initial != n3.spec.initial
    assert rep.spec.accepting == n3.spec.accepting and rep.budget == n3.budget == SOURCE_BUDGET
    assert rep.sources == n3.sources and _same_network(rep.init, n3.init)
    assert rep.init_states is n3.init_states is not None  # n3's two sources: distilled on their states
    # the retry is n3's own task from the replacement's network; the target starts from the retry's
    retry = jobs["n3.retry1"]
    assert retry.spec.initial == n3.spec.initial and retry.sources[0].vertex_id == "n3.repair1"
    assert _same_network(retry.init, run.outcomes["n3.repair1"].network)
    assert _same_network(jobs["target"].init, run.outcomes["n3.retry1"].network)  # n3 → target, β = 1
    # paid: the repair tasks count in the curriculum and come out of the target's budget
    results = _results(plan, run, REPAIR)
    spent = sum(o.result.interactions for vid, o in run.outcomes.items() if vid != "target")
    assert results.curriculum_interactions == spent
    assert jobs["target"].budget == SETTINGS.budget - spent
    rows = {t.vertex_id: t for t in results.tasks}
    assert rows["n3"].handoff == "replaced" and rows["n3.retry1"].handoff == "transferred"
    assert rows["n3.repair1"].handoff == "transferred"  # into the retry
    write_all(tmp_path, results, run.order, run.outcomes)
    back = load_results(tmp_path / "results.json")
    assert back.repairs == (record,)
    assert json.loads((tmp_path / "results.json").read_text())["repairs"][0]["handed_on"] == "n3.retry1"
    caption = str(summary_table(results).caption)
    assert "repair n3 #1 (stopped on a plateau" in caption and "handed on n3.retry1" in caption


def test_when_the_retry_misses_the_replacement_goes_on(tmp_path, monkeypatch):
    jobs: dict[str, TaskJob] = {}
    _scripted(monkeypatch, {**ALL_REACH, "n3": False, "n3.repair1": True, "n3.retry1": False}, jobs)
    run = execute(repair_plan(), tmp_path, SETTINGS, REPAIR)
    (record,) = run.repairs
    assert (record.retry, record.retry_reached, record.handed_on) == ("n3.retry1", False, "n3.repair1")
    assert _same_network(jobs["target"].init, run.outcomes["n3.repair1"].network)
    rows = {t.vertex_id: t for t in _results(repair_plan(), run, REPAIR).tasks}
    assert rows["n3"].handoff == rows["n3.retry1"].handoff == "replaced"
    assert rows["n3.repair1"].handoff == "transferred"


def test_a_replacement_that_misses_leaves_the_source_as_without_repair(tmp_path, monkeypatch):
    jobs: dict[str, TaskJob] = {}
    _scripted(monkeypatch, {**ALL_REACH, "n3": False, "n3.repair1": False}, jobs)
    run = execute(repair_plan(), tmp_path, SETTINGS, REPAIR)
    (record,) = run.repairs
    assert (record.replacement, record.replacement_reached, record.retry) == ("n3.repair1", False, None)
    assert record.handed_on == "n3" and "n3.retry1" not in run.outcomes
    assert jobs["target"].init is None and jobs["target"].sources[0].dropped  # below the floor: dropped


def test_a_second_attempt_tries_the_next_replacement(tmp_path, monkeypatch):
    plan = _plan("pogo_stick", "repair_failed_sources = true")
    assert [r.kind for r in plan.curriculum.vertex("n7").repairs] == ["between", "smaller_world"]
    jobs: dict[str, TaskJob] = {}
    reached = {v.id: True for v in plan.curriculum.vertices if not v.is_target}
    _scripted(monkeypatch, {**reached, "n7": False, "n7.repair1": False, "n7.repair2": True}, jobs)
    config = dataclasses.replace(REPAIR, repairs_per_source=2)
    run = execute(plan, tmp_path, RunSettings(budget=12_000, seed=0, workers=1), config)
    assert run.order[3] == ("n7", "n7.repair1", "n7.repair2", "n7.retry2")
    first, second = run.repairs
    assert (first.attempt, first.kind, first.replacement_reached, first.handed_on) == (
        1,
        "between",
        False,
        "n7",
    )
    assert (second.attempt, second.kind, second.replacement_reached) == (2, "smaller_world", True)
    assert jobs["n7.repair2"].spec.initial == plan.curriculum.vertex("n7").repairs[1].initial
    assert second.handed_on == ("n7.retry2" if second.retry_reached else "n7.repair2")
    handed = run.outcomes[second.handed_on].network
    assert _same_network(jobs["target"].init, handed)


@pytest.mark.parametrize("floor", [0.1, 1.0])
def test_only_a_source_the_floor_rule_would_drop_is_repaired(tmp_path, monkeypatch, floor):
    """A source that missed its threshold at success 0.3 is handed on (the default floor 0.1 keeps it), so it
    is not repaired; with failed_source_floor = 1 every source that missed is."""
    jobs: dict[str, TaskJob] = {}
    _scripted(monkeypatch, {**ALL_REACH, "n3": False}, jobs, failed_success=0.3)
    config = dataclasses.replace(REPAIR, failed_source_floor=floor)
    run = execute(repair_plan(), tmp_path, SETTINGS, config)
    assert [r.vertex_id for r in run.repairs] == ([] if floor < 0.3 else ["n3"])
    assert ("n3.repair1" in run.outcomes) == (floor > 0.3)


def test_a_plan_without_repairs_gets_a_record_of_none_and_hands_the_source_on(tmp_path, monkeypatch):
    jobs: dict[str, TaskJob] = {}
    _scripted(monkeypatch, {**ALL_REACH, "n3": False}, jobs)
    run = execute(_plan("tree_and_rock"), tmp_path, SETTINGS, REPAIR)
    (record,) = run.repairs
    assert (record.vertex_id, record.kind, record.replacement, record.handed_on) == ("n3", None, None, "n3")
    assert set(run.outcomes) == {"n1", "n2", "n3", "target"}
    caption = str(summary_table(_results(_plan("tree_and_rock"), run, REPAIR)).caption)
    assert "no easier task in the plan; n3 handed on as it is" in caption


def test_a_repair_with_no_budget_left_is_recorded_and_not_trained(tmp_path, monkeypatch):
    jobs: dict[str, TaskJob] = {}
    _scripted(monkeypatch, {**ALL_REACH, "n3": False}, jobs)
    # N / 2 = 1,536 = the three sources' 512: nothing is left for a repair task
    run = execute(repair_plan(), tmp_path, RunSettings(budget=3_072, seed=3, workers=1), REPAIR)
    (record,) = run.repairs
    assert record.replacement is None and record.reason.endswith("no budget left for the replacement")
    assert set(run.outcomes) == {"n1", "n2", "n3", "target"} and "n3.repair1" not in jobs
    assert "n3 handed on as it is" in str(summary_table(_results(repair_plan(), run, REPAIR)).caption)


def test_with_the_option_off_the_run_is_the_one_without_repairs(tmp_path, monkeypatch):
    """The same numbers from the plan with repairs (its option then off) and the plan compiled without."""
    jobs: dict[str, TaskJob] = {}
    _scripted(monkeypatch, {**ALL_REACH, "n3": False}, jobs)
    plain = _plan("tree_and_rock")
    assert not any(v.repairs for v in plain.curriculum.vertices)
    off = execute(repair_plan(), tmp_path / "off", SETTINGS, TINY)
    before = execute(plain, tmp_path / "plain", SETTINGS, TINY)
    assert off.repairs == () and off.order == before.order == plain.curriculum.stages
    assert {v: o.result.numbers() for v, o in off.outcomes.items()} == {
        v: o.result.numbers() for v, o in before.outcomes.items()
    }
    assert "repairs" not in json.loads(_text(tmp_path, plain, before))


def _text(tmp_path, plan, run) -> str:
    write_all(tmp_path / "w", _results(plan, run, TINY), run.order, run.outcomes)
    return (tmp_path / "w" / "results.json").read_text()


def test_the_same_plan_and_seed_repair_alike_and_a_resume_matches(tmp_path, monkeypatch):
    jobs: dict[str, TaskJob] = {}
    script = {**ALL_REACH, "n1": False, "n3": False, "n1.repair1": True, "n3.repair1": True}
    _scripted(monkeypatch, script, jobs)
    first = execute(repair_plan(), tmp_path / "a", SETTINGS, REPAIR)
    second = execute(repair_plan(), tmp_path / "b", SETTINGS, REPAIR)
    assert [r.vertex_id for r in first.repairs] == ["n1", "n3"]
    assert first.repairs == second.repairs and first.order == second.order
    numbers = {v: o.result.numbers() for v, o in first.outcomes.items()}
    assert numbers == {v: o.result.numbers() for v, o in second.outcomes.items()}
    # a run that stopped after n3's replacement: its retry and the target are trained again, the rest loaded
    for vid in ("n3.retry1", "target"):
        checkpoint_path(tmp_path / "b", vid).unlink()
    jobs.clear()
    resumed = execute(repair_plan(), tmp_path / "b", SETTINGS, REPAIR, resume=True)
    assert sorted(jobs) == ["n3.retry1", "target"]
    assert "n3.repair1" in resumed.resumed and resumed.repairs == first.repairs
    assert {v: o.result.numbers() for v, o in resumed.outcomes.items()} == numbers


def test_budgets_follow_the_predictions_when_asked():
    plan = _plan("pogo_stick", "budget_by_prediction = true")
    plan = dataclasses.replace(plan, training=dataclasses.replace(plan.training, source_budget=None))
    sources = [v for stage in plan.curriculum.stages[:-1] for v in stage]
    settings = RunSettings(budget=1_200_000, seed=0)
    share = task_budgets(plan, settings, sources)
    equal = source_budgets(plan, settings, sources, TINY)
    assert equal == {v: share for v in sources}  # the option off: equal shares, predictions or not
    by = source_budgets(plan, settings, sources, dataclasses.replace(TINY, budget_by_prediction=True))
    predicted = {v: plan.curriculum.vertex(v).predicted_interactions for v in sources}
    assert sum(by.values()) <= share * len(sources) and sum(by.values()) > share * len(sources) - len(sources)
    ratio = {v: by[v] / predicted[v] for v in sources}
    assert max(ratio.values()) - min(ratio.values()) < 1e-3 * min(ratio.values())
    assert by["n7"] == max(by.values())
    plain = _plan("pogo_stick")  # no predictions in the plan: equal shares
    plain_sources = [v for stage in plain.curriculum.stages[:-1] for v in stage]
    config = dataclasses.replace(TINY, budget_by_prediction=True)
    assert set(source_budgets(plain, settings, plain_sources, config).values()) == {
        task_budgets(plain, settings, plain_sources)
    }


@pytest.mark.parametrize("factor", [0.0, 1.0, 5.0])
def test_the_plateau_minimum_follows_the_prediction_and_never_falls_below_the_fixed_one(factor):
    plan = _plan("pogo_stick", "plateau_min_predicted = 5.0")
    config = dataclasses.replace(TINY, plateau_min_predicted=factor)
    for v in plan.curriculum.vertices:
        if v.is_target:
            continue
        assert v.predicted_interactions is not None
        got = plateau_minimum(plan, v.id, config)
        expected = max(20_000, -(-factor * v.predicted_interactions // 1)) if factor else 20_000
        assert got == expected >= config.plateau_min_interactions
    n7 = plan.curriculum.vertex("n7").predicted_interactions
    assert (
        n7 is not None
        and plateau_minimum(plan, "n7", dataclasses.replace(TINY, plateau_min_predicted=5.0)) > 20_000
    )


def test_the_jobs_carry_the_predicted_plateau_minimum_and_budgets(tmp_path, monkeypatch):
    plan = _plan("tree_and_rock", "plateau_min_predicted = 40.0", "budget_by_prediction = true")
    plan = dataclasses.replace(plan, training=dataclasses.replace(plan.training, source_budget=None))
    jobs: dict[str, TaskJob] = {}
    _scripted(monkeypatch, ALL_REACH, jobs)
    config = dataclasses.replace(TINY, plateau_min_predicted=40.0, budget_by_prediction=True)
    settings = RunSettings(budget=3_072, seed=0, workers=1)
    execute(plan, tmp_path, settings, config)
    budgets = source_budgets(plan, settings, ["n1", "n2", "n3"], config)
    assert len(set(budgets.values())) > 1  # n3's prediction differs from n1's and n2's
    for vid in ("n1", "n2", "n3"):
        assert jobs[vid].config.plateau_min_interactions == plateau_minimum(plan, vid, config) > 20_000
        assert jobs[vid].budget == budgets[vid]
    assert jobs["target"].config.plateau_min_interactions == 20_000 and not jobs["target"].stop_on_plateau


def test_agcl_run_prints_and_records_the_repairs(tmp_path, capsys):
    """End to end: real training, a source threshold no source can reach in its budget."""
    from agcl.cli import main

    plan = repair_plan()
    training = dataclasses.replace(
        plan.training,
        options=(
            *plan.training.options,
            ("batch_size", 32),
            ("hidden", "16,16"),
            ("learning_starts", 200),
            ("num_envs", 8),
            ("failed_source_floor", 1.0),  # every source that missed is repaired
        ),
        source_budget=256,
    )
    path = tmp_path / "plan.json"
    dump_plan(dataclasses.replace(plan, training=training), path)
    out = tmp_path / "run"
    assert (
        main(["run", str(path), "--out", str(out), "--budget", "3072", "--seed", "0", "--workers", "1"]) == 0
    )
    printed = capsys.readouterr().out
    doc = json.loads((out / "results.json").read_text())
    assert doc["repairs"] and {r["vertex_id"] for r in doc["repairs"]} <= {"n1", "n2", "n3"}
    for r in doc["repairs"]:
        assert f"repair {r['vertex_id']} #1 (" in printed
    trained = {t["vertex_id"] for t in doc["tasks"]}
    assert all(r["replacement"] in trained for r in doc["repairs"] if r["replacement"] is not None)
    assert doc["curriculum_interactions"] == sum(
        t["interactions"] for t in doc["tasks"] if not t["is_target"]
    )
