"""A plan's tasks in the order the benchmark scripts report them: stage by stage as the curriculum trains them
(vertex order within a stage, as the plan lists it), then any task of the plan outside the stages."""

from __future__ import annotations

from agcl_dsl.plan import Plan
from runtime.schedule import task_specs
from runtime.train import TaskSpec


def tasks_in_order(plan: Plan) -> list[TaskSpec]:
    specs = task_specs(plan)
    order = [v for stage in plan.curriculum.stages for v in stage]
    order += [v for v in specs if v not in order]
    return [specs[v] for v in order]
