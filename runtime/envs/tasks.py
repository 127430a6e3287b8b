"""The task a single (gymnasium) env is built for: the paper's target task of a domain, or a task of a plan.

`example_task(env_id)` reads the shipped example the catalogue names for `env_id`
(`agcl_dsl.environments.example_path`: examples/pogo_stick.agcl for the grid, turtlebot.agcl for both
Turtlebot ids, panda.agcl for the Panda) with the front end (`agcl_dsl.frontend.load_model`: parsed and
checked, no curriculum is compiled) and takes its classes, its target's initial state and its environment
settings, so the default task has one source, the example, in a wheel as in a checkout. It is read once per
process. `plan_task(plan, task)` takes the same from vertex `task` of a compiled plan (`load_plan` validates
it; a task the plan does not have is `UnknownTask`, naming the ones it has).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from agcl_dsl.environments import example_path
from agcl_dsl.plan import PlanClass, load_plan, plan_classes
from runtime.envs.errors import UnknownTask


@dataclass(frozen=True, slots=True)
class EnvTask:
    classes: tuple[PlanClass, ...]
    initial: tuple[tuple[str, float], ...]  # the OOMDP initial state, ("class.param", value)
    settings: tuple[tuple[str, Any], ...]  # the environment settings, (key, value)


@functools.cache
def example_task(env_id: str) -> EnvTask:
    """The target task of the example shipped for `env_id`."""
    from agcl_dsl.frontend import load_model  # the front end is only needed here (and once)

    model = load_model(example_path(env_id))
    return EnvTask(plan_classes(model), tuple(model.target.initial), model.environment.settings)


def plan_task(plan: str | Path, task: str) -> EnvTask:
    """Vertex `task` of the plan at `plan`."""
    loaded = load_plan(Path(plan))
    known = [v.id for v in loaded.curriculum.vertices]
    if task not in known:
        raise UnknownTask(f"the plan has no task {task!r} (its tasks: {', '.join(known)})", file=plan)
    vertex = loaded.curriculum.vertex(task)
    return EnvTask(loaded.classes, vertex.initial, loaded.environment.settings)
