"""The executor: stages from the edges, seeds independent of order, budgets, resume from checkpoints."""

from __future__ import annotations

import dataclasses
import os
import signal
import threading
import time

import pytest

import runtime.executor
from runtime.dqn import DQNConfig
from runtime.executor import (
    CurriculumError,
    LocalBackend,
    RunInterrupted,
    RunSettings,
    checkpoint_path,
    execute,
    stages,
    task_budgets,
    task_seed,
    task_specs,
)
from runtime.train import TaskJob, train_task
from solver.plan import PlanEdge, PlanThreshold
from tests.runtime.compiled import compiled_plan

TINY = DQNConfig(learning_starts=200, batch_size=32, hidden=(16, 16), num_envs=8)


def test_stages_are_topological_and_end_with_the_target():
    plan = compiled_plan("pogo_stick")
    order = stages(plan)
    position = {vid: i for i, stage in enumerate(order) for vid in stage}
    assert order[-1] == ("target",)
    assert set(position) == {v.id for v in plan.curriculum.vertices}
    for e in plan.curriculum.edges:
        assert position[e.src] < position[e.dst]
    assert stages(plan, scratch=True) == (("target",),)


def test_a_cycle_is_a_curriculum_error():
    plan = compiled_plan("pogo_stick")
    first = plan.curriculum.edges[0].src
    cyclic = dataclasses.replace(
        plan.curriculum, edges=plan.curriculum.edges + (PlanEdge("target", first, 0.0, 1.0),)
    )
    with pytest.raises(CurriculumError, match="cycle"):
        stages(dataclasses.replace(plan, curriculum=cyclic))


def test_task_seeds_depend_on_seed_and_vertex_only():
    assert task_seed(0, "a") == task_seed(0, "a")
    assert len({task_seed(s, v) for s in range(3) for v in ("a", "b", "target")}) == 9


def test_sources_never_take_more_than_half_the_budget():
    plan = compiled_plan("pogo_stick")
    sources = [vid for stage in stages(plan)[:-1] for vid in stage]
    per_source = task_budgets(plan, RunSettings(budget=10_000, seed=0), sources)
    assert per_source * len(sources) <= 5_000


def test_resume_skips_finished_tasks_and_matches_an_uninterrupted_run(tmp_path, monkeypatch):
    plan = compiled_plan("tree_and_rock")
    settings = RunSettings(budget=3_000, seed=1, workers=1)
    full = execute(plan, tmp_path / "full", settings, TINY)
    first = full.order[0][0]
    assert execute(plan, tmp_path / "full", settings, TINY).resumed == ()  # no resume: checkpoints ignored
    # a partial run: only the first task is finished (its checkpoint is what the crash left behind)
    partial_dir = tmp_path / "partial"
    partial_dir.mkdir()
    path = checkpoint_path(tmp_path / "full", first)
    checkpoint_path(partial_dir, first).parent.mkdir(parents=True)
    checkpoint_path(partial_dir, first).write_bytes(path.read_bytes())
    trained: list[str] = []

    def recording_train_task(job, progress=None):
        trained.append(job.spec.vertex_id)
        return train_task(job, progress)

    monkeypatch.setattr(runtime.executor, "train_task", recording_train_task)
    resumed = execute(plan, partial_dir, settings, TINY, resume=True)
    assert resumed.resumed == (first,)
    assert first not in trained and len(trained) == len(full.outcomes) - 1
    for vid, outcome in full.outcomes.items():
        assert resumed.outcomes[vid].result.numbers() == outcome.result.numbers()


def test_a_killed_worker_process_interrupts_the_run():
    plan = compiled_plan("tree_and_rock")
    specs = task_specs(plan)
    never = PlanThreshold("success", 2.0, 40)  # unreachable: the jobs run until they are killed
    jobs = [
        TaskJob(specs[vid], TINY, never, 10_000_000, task_seed(0, vid), None) for vid in stages(plan)[0][:2]
    ]
    assert len(jobs) == 2

    def kill_a_worker(backend: LocalBackend) -> None:
        deadline = time.monotonic() + 60
        while backend._pool is None or not backend._pool._processes:
            if time.monotonic() > deadline:
                return
            time.sleep(0.05)
        time.sleep(1.0)
        os.kill(next(iter(backend._pool._processes)), signal.SIGKILL)

    with LocalBackend(2) as backend:
        killer = threading.Thread(target=kill_a_worker, args=(backend,))
        killer.start()
        with pytest.raises(RunInterrupted, match="worker process died"):
            list(backend.run(jobs, lambda *_: None))
        killer.join()


def test_wide_combined_sources_are_distilled_back_to_the_base_width(tmp_path):
    plan = compiled_plan("pogo_stick")
    merged = {e.dst for e in plan.curriculum.edges if len(plan.curriculum.in_edges(e.dst)) > 1}
    assert merged - {"target"}, "the pogo-stick graph merges two sources into one task"
    config = dataclasses.replace(TINY, distill_width_factor=1.0, distill_steps=20)
    run = execute(plan, tmp_path, RunSettings(budget=2_000, seed=0, workers=1), config)
    for vid, outcome in run.outcomes.items():
        if vid in merged and vid != "target":
            assert outcome.result.distilled
            assert outcome.network["hidden"] == list(TINY.hidden)
    assert run.outcomes["target"].result.transferred
    assert not run.outcomes["target"].result.distilled
