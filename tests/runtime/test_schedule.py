"""The schedule: the plan's stages, seeds independent of order, the sources' share of the budget."""

from __future__ import annotations

import dataclasses

from agcl_dsl.plan import PlanEdge, check_integrity
from runtime.executor import RunSettings
from runtime.schedule import stages, task_budgets, task_seed
from tests.runtime.compiled import compiled_plan


def test_the_stages_are_the_plans_and_end_with_the_target():
    plan = compiled_plan("pogo_stick")
    order = stages(plan)
    assert order == plan.curriculum.stages and len(order) > 1
    position = {vid: i for i, stage in enumerate(order) for vid in stage}
    assert order[-1] == ("target",)
    assert set(position) == {v.id for v in plan.curriculum.vertices}
    for e in plan.curriculum.edges:
        assert position[e.src] < position[e.dst]
    assert stages(plan, scratch=True) == (("target",),)


def test_the_stages_are_read_not_recomputed():
    """Stages as written are what runs (the plan's integrity check, not the executor, guards their order)."""
    plan = compiled_plan("pogo_stick")
    merged = (tuple(sorted(v for s in plan.curriculum.stages[:-1] for v in s)), ("target",))
    edges = tuple(e for e in plan.curriculum.edges if e.dst == "target")
    edges = tuple(PlanEdge(e.src, e.dst, e.jump, 1.0 / len(edges)) for e in edges)
    flat = dataclasses.replace(
        plan, curriculum=dataclasses.replace(plan.curriculum, edges=edges, stages=merged)
    )
    check_integrity(flat)
    assert stages(flat) == merged


def test_task_seeds_depend_on_seed_and_vertex_only():
    assert task_seed(0, "a") == task_seed(0, "a")
    assert len({task_seed(s, v) for s in range(3) for v in ("a", "b", "target")}) == 9


def test_sources_never_take_more_than_half_the_budget():
    plan = compiled_plan("pogo_stick")
    sources = [vid for stage in stages(plan)[:-1] for vid in stage]
    per_source = task_budgets(plan, RunSettings(budget=10_000, seed=0), sources)
    assert per_source * len(sources) <= 5_000
