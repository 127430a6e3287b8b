"""The methods a benchmark compares, by name: AGCL's curricula and the baselines, under one contract.

Every method is a function `run(plan, out_dir, settings, config, progress=None) -> MethodResult`. It builds
its environments from the plan (`runtime.executor.task_specs` + `runtime.train.make_product_env`), learns
with the plan's DQN (`config`, from `plan.training.options`), draws its seeds from `settings.seed` and spends
at most `settings.budget` interactions, every interaction it has with any environment counted (source tasks,
the teacher's other tasks, Alice's self-play episodes). What it reports is the same for all methods, so a
benchmark can put them in one table: `MethodResult`. A method is called through `run_method`, which also
measures its wall time (one stopwatch for all methods).

`METHODS` maps each name to "module:function"; the module is imported only when the method runs, so listing
the methods imports nothing heavy. `SINGLE_TASK` names the methods that train exactly one task (scratch,
GSRS), whose job and report are split out (`single_task`) for `agcl bench --batch-seeds`.
"""

from __future__ import annotations

import dataclasses
import importlib
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, cast

if TYPE_CHECKING:
    from agcl_dsl.plan import Plan
    from runtime.dqn import DQNConfig
    from runtime.executor import RunSettings
    from runtime.train import TaskJob, TaskOutcome

Progress = Callable[[str, int, float], None]  # (task id, interactions so far, rolling success)


@dataclass(frozen=True, slots=True)
class MethodResult:
    """One (method, seed) run, in the terms every method shares.

    `time_to_threshold` counts every interaction until the target's threshold first held; when it never
    held (`reached` is False, the run is censored) it is every interaction spent, a lower bound.
    `source_interactions` are the interactions spent on anything but the target task itself (curriculum
    sources, the teacher's source tasks, Alice's episodes); `target_interactions` those spent on the target.
    `curve` is the target's rolling success against the interactions counted so far (all of them, so a
    curriculum's curve starts at its source interactions, as the paper plots it). `wall_time_s` is the
    seconds the method took and `cpu_time_s` the CPU seconds it used (its process's user + system time and
    that of the child processes it waited for), as `run_method` measured them (0 from a method function
    called directly).
    """

    method: str
    seed: int
    budget: int
    reached: bool
    time_to_threshold: int
    source_interactions: int
    target_interactions: int
    final_success: float
    curve: tuple[tuple[int, float], ...]
    wall_time_s: float = 0.0
    cpu_time_s: float = 0.0
    details: dict[str, Any] = field(default_factory=dict)  # method-specific numbers, JSON-able

    @property
    def censored(self) -> bool:
        return not self.reached

    def untimed(self) -> MethodResult:
        """The result without its wall and CPU times: what two runs of the same seed must agree on."""
        return dataclasses.replace(self, wall_time_s=0.0, cpu_time_s=0.0)


RunMethod = Callable[..., MethodResult]

METHODS: dict[str, str] = {
    "agcl-graph": "runtime.baselines.curriculum:run",
    "agcl-sequence": "runtime.baselines.curriculum:run",
    "agcl-paper": "runtime.baselines.curriculum:run",
    "agcl-auto": "runtime.baselines.curriculum:run_auto",
    "scratch": "runtime.baselines.scratch:run",
    "teacher-student": "runtime.baselines.teacher_student:run",
    "gsrs": "runtime.baselines.gsrs:run",
    "qrm": "runtime.baselines.qrm:run",
    "self-play": "runtime.baselines.self_play:run",
}


# The methods that train exactly one task through `runtime.train.train_task`: their module also has
# `job(plan, settings, config) -> TaskJob` (that task) and `result(out_dir, outcome, settings)` (what `run`
# makes of its outcome), so that several seeds can be trained side by side (`runtime.lockstep`).
SINGLE_TASK: dict[str, str] = {"scratch": "runtime.baselines.scratch", "gsrs": "runtime.baselines.gsrs"}


class SingleTask(Protocol):
    def job(self, plan: Plan, settings: RunSettings, config: DQNConfig) -> TaskJob: ...

    def result(self, out_dir: Path, outcome: TaskOutcome, settings: RunSettings) -> MethodResult: ...


def single_task(name: str) -> SingleTask:
    """The module of a method that trains one task (`SINGLE_TASK`), imported on first use."""
    return cast("SingleTask", importlib.import_module(SINGLE_TASK[name]))


def method_function(name: str) -> RunMethod:
    """The run function of a method (imported on first use)."""
    try:
        module_name, function = METHODS[name].split(":")
    except KeyError:
        raise ValueError(f"unknown method {name!r}; known: {', '.join(sorted(METHODS))}") from None
    return getattr(importlib.import_module(module_name), function)


def run_method(
    name: str,
    plan: Plan,
    out_dir: Path,
    settings: RunSettings,
    config: DQNConfig,
    progress: Progress | None = None,
) -> MethodResult:
    """Runs the method `name`; its result under that name, with the wall and CPU time the run took."""
    start, cpu = time.perf_counter(), _cpu_seconds()
    result = method_function(name)(plan, out_dir, settings, config, progress)
    return dataclasses.replace(
        result, method=name, wall_time_s=time.perf_counter() - start, cpu_time_s=_cpu_seconds() - cpu
    )


def _cpu_seconds() -> float:
    """User + system CPU seconds of this process and of its children that have been waited for."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system
