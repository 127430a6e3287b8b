"""The transfer policy: failed sources dropped from their successors' Σβ·Q (or kept, above the floor or when
asked), every task on a base-width network."""

from __future__ import annotations

import dataclasses

import pytest
import torch

import runtime.backends
from runtime.dqn import DQNConfig, network_from_state
from runtime.executor import RunSettings, execute
from runtime.results import build_results
from runtime.results_model import RunInfo
from runtime.train import TaskJob, train_task
from tests.runtime.compiled import compiled_plan

TINY = DQNConfig(learning_starts=200, batch_size=32, hidden=(16, 16), num_envs=8)


def test_wide_combined_sources_are_distilled_back_to_the_base_width(tmp_path):
    plan = compiled_plan("pogo_stick")
    merged = {e.dst for e in plan.curriculum.edges if len(plan.curriculum.in_edges(e.dst)) > 1}
    assert merged - {"target"}, "the pogo-stick graph merges two sources into one task"
    config = dataclasses.replace(
        TINY,
        distill_width_factor=1.0,
        distill_steps=20,
        distill_before_training=False,
        drop_failed_sources=False,
    )
    run = execute(plan, tmp_path, RunSettings(budget=2_000, seed=0, workers=1), config)
    for vid, outcome in run.outcomes.items():
        if vid in merged and vid != "target":
            assert outcome.result.distilled
            assert outcome.network["hidden"] == list(TINY.hidden)
    assert run.outcomes["target"].result.transferred
    assert not run.outcomes["target"].result.distilled


def _scripted(monkeypatch, failing: set[str], jobs: dict[str, TaskJob], failed_success: float = 0.0) -> None:
    """train_task as it is, but the tasks in `failing` report that they missed their threshold with a final
    success of `failed_success`, and all the others that they reached it; every job is recorded."""

    def scripted_train_task(job, progress=None):
        jobs[job.spec.vertex_id] = job
        outcome = train_task(job, progress)
        reached = job.spec.vertex_id not in failing
        result = dataclasses.replace(
            outcome.result,
            reached_threshold=reached,
            threshold_interactions=outcome.result.interactions if reached else None,
            stop_reason="threshold" if reached else "budget",
            final_success=outcome.result.final_success if reached else failed_success,
        )
        return dataclasses.replace(outcome, result=result)

    monkeypatch.setattr(runtime.backends, "train_task", scripted_train_task)


def test_a_failed_source_is_left_out_of_its_successors_initial_network(tmp_path, monkeypatch):
    plan = compiled_plan("pogo_stick")
    in_edges = {e.src: e.beta for e in plan.curriculum.in_edges("n4")}
    assert sorted(in_edges) == ["n2", "n3"]
    jobs: dict[str, TaskJob] = {}
    _scripted(monkeypatch, {"n2"}, jobs)
    config = dataclasses.replace(TINY, distill_before_training=False)
    run = execute(plan, tmp_path, RunSettings(budget=2_000, seed=0, workers=1), config)
    uses = {u.vertex_id: u for u in jobs["n4"].sources}
    assert uses["n2"].dropped and uses["n2"].weight == 0.0
    assert not uses["n3"].dropped
    assert uses["n3"].weight == pytest.approx(sum(in_edges.values()))  # the kept β rescaled to the total
    n3 = network_from_state(run.outcomes["n3"].network)
    init = network_from_state(jobs["n4"].init)
    assert init[0].out_features == TINY.hidden[0]  # one source's width: n2 is not in it
    x = torch.randn(64, n3[0].in_features)
    with torch.no_grad():
        torch.testing.assert_close(init(x), uses["n3"].weight * n3(x))
    assert run.outcomes["n2"].result.sources == ()
    results = build_results(
        plan, "0" * 64, run.order, run.outcomes, _run_info(), config, 1.0
    )  # the schema holds the new fields
    rows = {t.vertex_id: t for t in results.tasks}
    assert rows["n2"].handoff == "dropped" and rows["n3"].handoff == "transferred"
    assert rows["target"].handoff is None
    assert rows["n4"].init == "transfer"


def test_a_task_whose_sources_all_failed_starts_from_scratch(tmp_path, monkeypatch):
    plan = compiled_plan("pogo_stick")
    jobs: dict[str, TaskJob] = {}
    _scripted(monkeypatch, {"n2", "n3"}, jobs)
    run = execute(plan, tmp_path, RunSettings(budget=2_000, seed=0, workers=1), TINY)
    assert jobs["n4"].init is None and all(u.dropped for u in jobs["n4"].sources)
    assert run.outcomes["n4"].result.init == "scratch" and not run.outcomes["n4"].result.transferred
    assert jobs["n5"].init is None  # n5's one source is n3
    assert jobs["n6"].init is not None  # n4 and n5 themselves "reached" theirs


def test_failed_sources_are_kept_when_asked(tmp_path, monkeypatch):
    plan = compiled_plan("pogo_stick")
    jobs: dict[str, TaskJob] = {}
    _scripted(monkeypatch, {"n2"}, jobs)
    config = dataclasses.replace(TINY, drop_failed_sources=False, distill_before_training=False)
    execute(plan, tmp_path, RunSettings(budget=2_000, seed=0, workers=1), config)
    assert not any(u.dropped for u in jobs["n4"].sources)
    assert network_from_state(jobs["n4"].init)[0].out_features == 2 * TINY.hidden[0]


def test_every_task_trains_a_base_width_network_by_default(tmp_path, monkeypatch):
    plan = compiled_plan("pogo_stick")
    jobs: dict[str, TaskJob] = {}
    _scripted(monkeypatch, set(), jobs)
    config = dataclasses.replace(TINY, distill_steps=20, distill_states=300)
    run = execute(plan, tmp_path, RunSettings(budget=4_000, seed=0, workers=1), config)
    merged = {e.dst for e in plan.curriculum.edges if len(plan.curriculum.in_edges(e.dst)) > 1}
    for vid, outcome in run.outcomes.items():
        assert outcome.network["hidden"] == list(TINY.hidden), vid
        assert outcome.result.init == (
            "distilled" if vid in merged else "transfer" if jobs[vid].init else "scratch"
        )
        if vid in merged:  # distilled on the states its sources kept, each a sample of at most 300
            sources = [e.src for e in plan.curriculum.in_edges(vid)]
            assert len(jobs[vid].init_states) == sum(len(run.outcomes[s].states) for s in sources)
            assert all(len(run.outcomes[s].states) <= 300 for s in sources)
            assert outcome.result.distill_wall_time_s > 0
    assert run.outcomes["target"].states is None  # the target has no successor to keep states for
    stacked = dataclasses.replace(config, distill_before_training=False)
    wide = execute(plan, tmp_path / "stacked", RunSettings(budget=4_000, seed=0, workers=1), stacked)
    assert wide.outcomes["n4"].network["hidden"] == [2 * h for h in TINY.hidden]
    assert wide.outcomes["n2"].states is None


def _run_info() -> RunInfo:
    return RunInfo(seed=0, budget=2_000, scratch=False, executor="local", workers=1, resumed=())


@pytest.mark.parametrize("failed_success, dropped", [(0.2, False), (0.05, True)])
def test_a_source_that_missed_its_threshold_is_handed_on_above_the_floor_and_dropped_below(
    tmp_path, monkeypatch, failed_success, dropped
):
    plan = compiled_plan("pogo_stick")
    jobs: dict[str, TaskJob] = {}
    _scripted(monkeypatch, {"n2"}, jobs, failed_success=failed_success)
    config = dataclasses.replace(TINY, distill_before_training=False, failed_source_floor=0.1)
    execute(plan, tmp_path, RunSettings(budget=2_000, seed=0, workers=1), config)
    use = {u.vertex_id: u for u in jobs["n4"].sources}["n2"]
    assert use.dropped == dropped
    if not dropped:
        assert use.weight == use.beta and jobs["n4"].init is not None
