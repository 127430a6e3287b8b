"""`runtime.baselines.curriculum`: a curriculum run as a benchmark method, its details per task, and what
each task's network started from (a target whose sources were all dropped starts from scratch)."""

from __future__ import annotations

import dataclasses

import pytest

from runtime.baselines.curriculum import run, start_of
from runtime.dqn import DQNConfig
from runtime.executor import RunSettings
from runtime.train import SourceUse
from tests.runtime.compiled import compiled_plan

TINY = DQNConfig(learning_starts=50, batch_size=16, hidden=(16, 16), num_envs=4, target_update=50)


def test_start_of_names_a_transfer_only_where_a_source_was_kept():
    kept, dropped = SourceUse("n1", 0.5, 1.0, False), SourceUse("n2", 0.5, 0.0, True)
    assert start_of(()) == "scratch"
    assert start_of((dropped,)) == "scratch"
    assert start_of((kept, dropped)) == "transferred"


@pytest.mark.parametrize(("drop", "start"), [(True, "scratch"), (False, "transferred")])
def test_a_target_whose_sources_all_failed_starts_from_scratch_when_they_are_dropped(tmp_path, drop, start):
    """A budget far too small for any source's threshold: every source fails below the floor, so with
    `drop_failed_sources` the target starts from scratch, and without it from their Σβ·Q."""
    plan = compiled_plan("tree_and_rock")
    config = dataclasses.replace(TINY, drop_failed_sources=drop, failed_source_floor=1.0)
    result = run(plan, tmp_path / "run", RunSettings(budget=1_200, seed=0, workers=1), config)
    tasks = result.details["tasks"]
    sources = [v.id for v in plan.curriculum.vertices if not v.is_target]
    assert sources and all(not tasks[vid]["reached"] for vid in sources)
    assert all(0.0 <= t["final_success"] <= 1.0 for t in tasks.values())
    assert tasks["target"]["start"] == result.details["target_start"] == start
    first = [vid for vid in sources if not plan.curriculum.in_edges(vid)]
    assert first and all(tasks[vid]["start"] == "scratch" for vid in first)


def test_the_details_count_each_tasks_relabelled_episodes(tmp_path):
    plan = compiled_plan("tree_and_rock")
    result = run(plan, tmp_path / "run", RunSettings(budget=1_200, seed=0, workers=1), TINY)
    assert {t["relabelled_episodes"] for t in result.details["tasks"].values()} == {0}  # no hindsight
