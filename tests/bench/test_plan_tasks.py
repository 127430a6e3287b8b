"""bench/plan_tasks.py: a plan's tasks stage by stage, each once, every task of the plan."""

from __future__ import annotations

from bench.plan_tasks import tasks_in_order
from runtime.schedule import task_specs
from tests.runtime.compiled import compiled_plan


def test_the_tasks_come_stage_by_stage_each_once():
    plan = compiled_plan("pogo_stick")
    ids = [spec.vertex_id for spec in tasks_in_order(plan)]
    assert ids == [v for stage in plan.curriculum.stages for v in stage]
    assert sorted(ids) == sorted(task_specs(plan)) and ids[-1] == "target"
