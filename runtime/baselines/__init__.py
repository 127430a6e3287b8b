"""The methods a benchmark compares, by name: AGCL's curricula and the baselines, under one contract.

Every method runs as a function `run(plan, out_dir, settings, config, progress=None) -> MethodResult`. It
builds its environments from the plan (`runtime.executor.task_specs` + `runtime.train.make_product_env`),
learns with the plan's DQN (`config`, from `plan.training.options`), draws its seeds from `settings.seed` and
spends at most `settings.budget` interactions, every interaction it has with any environment counted (source
tasks, the teacher's other tasks, Alice's self-play episodes). What it reports is the same for all methods,
so a benchmark can put them in one table: `MethodResult`. A method is called through `run_method`, which
also measures its wall time (one stopwatch for all methods).

`METHODS` is the registry: one `Method` per name, naming where its code is ("module:function", imported
only when the method runs, so listing the methods imports nothing heavy). A method that trains exactly one
task (scratch, GSRS: `SINGLE_TASK`) names only the function that builds that task's job; its training,
checkpoint and report are the registry entry's own (`Method.job`, `Method.result`, `Method.run`), split so
that `agcl bench --batch-seeds` trains several seeds' jobs side by side (`single_task`).
"""

from __future__ import annotations

import dataclasses
import importlib
import os
import time
from collections.abc import Callable, Iterable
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

    @classmethod
    def of(
        cls,
        method: str,
        settings: RunSettings,
        reached_at: int | None,
        spent: int,
        source_interactions: int,
        target_interactions: int,
        final_success: float,
        curve: Iterable[tuple[int, float]],
        details: dict[str, Any],
    ) -> MethodResult:
        """A run of `settings` (its seed, its budget) that first held the threshold after `reached_at`
        interactions (None: never, the run is censored at the `spent` interactions it made)."""
        return cls(
            method=method,
            seed=settings.seed,
            budget=settings.budget,
            reached=reached_at is not None,
            time_to_threshold=reached_at if reached_at is not None else spent,
            source_interactions=source_interactions,
            target_interactions=target_interactions,
            final_success=final_success,
            curve=tuple(curve),
            details=details,
        )


# a method's run: (plan, out_dir, settings, config, progress=None) -> MethodResult (module docstring)
RunMethod = Callable[..., MethodResult]


class SingleTask(Protocol):
    """A method that trains exactly one task through `runtime.train.train_task`, in two halves: the job it
    trains and the report of the trained job (`runtime.lockstep` trains several seeds' jobs side by side)."""

    def job(self, plan: Plan, settings: RunSettings, config: DQNConfig) -> TaskJob: ...

    def result(self, out_dir: Path, outcome: TaskOutcome, settings: RunSettings) -> MethodResult: ...


@dataclass(frozen=True, slots=True)
class Method:
    """A method of the registry: its name and its code, "module:function" imported on first use.

    A method names either its run function (`runs`, a `RunMethod`) or, when it trains exactly one task, the
    function that builds that task's `TaskJob` from (plan, settings, config) (`trains`); the training, the
    checkpoint and the report are then the same for every such method (`job`, `result`, `run`: the entry
    is a `SingleTask`)."""

    name: str
    runs: str | None = None
    trains: str | None = None

    def __post_init__(self) -> None:
        if (self.runs is None) == (self.trains is None):
            raise ValueError(f"method {self.name!r} needs either a run function or a job function")

    @property
    def single_task(self) -> bool:
        return self.trains is not None

    @property
    def run(self) -> RunMethod:
        """The function that runs the method (imported on first use); a single-task method's trains its job
        (`runtime.train.train_task`) and reports the outcome (`result`)."""
        if self.runs is not None:
            return cast("RunMethod", _load(self.runs))
        from runtime.train import train_task

        return lambda plan, out_dir, settings, config, progress=None: self.result(
            out_dir, train_task(self.job(plan, settings, config), progress), settings
        )

    def job(self, plan: Plan, settings: RunSettings, config: DQNConfig) -> TaskJob:
        """The one task a single-task method trains."""
        if self.trains is None:
            raise ValueError(f"method {self.name!r} does not train a single task")
        return _load(self.trains)(plan, settings, config)

    def result(self, out_dir: Path, outcome: TaskOutcome, settings: RunSettings) -> MethodResult:
        """The trained task, checkpointed under out_dir as the executor would, in the benchmark's terms."""
        from runtime.baselines.curriculum import result_of
        from runtime.baselines.target import finished

        return result_of(self.name, finished(out_dir, outcome), settings)


def _load(where: str) -> Callable[..., Any]:
    module_name, function = where.split(":")
    return getattr(importlib.import_module(module_name), function)


METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method("agcl-graph", runs="runtime.baselines.curriculum:run"),
        Method("agcl-sequence", runs="runtime.baselines.curriculum:run"),
        Method("agcl-paper", runs="runtime.baselines.curriculum:run"),
        Method("agcl-auto", runs="runtime.baselines.curriculum:run_auto"),
        Method("scratch", trains="runtime.baselines.scratch:job"),
        Method("teacher-student", runs="runtime.baselines.teacher_student:run"),
        Method("gsrs", trains="runtime.baselines.gsrs:job"),
        Method("qrm", runs="runtime.baselines.qrm:run"),
        Method("self-play", runs="runtime.baselines.self_play:run"),
    )
}

# The methods that train exactly one task (`Method.single_task`): several of their seeds can be trained
# side by side (`runtime.lockstep`, `agcl bench --batch-seeds`).
SINGLE_TASK: frozenset[str] = frozenset(name for name, m in METHODS.items() if m.single_task)


def single_task(name: str) -> SingleTask:
    """The registry's entry of a method that trains one task (`SINGLE_TASK`)."""
    method = METHODS[name]
    if not method.single_task:
        raise ValueError(f"method {name!r} does not train a single task")
    return method


def method_function(name: str) -> RunMethod:
    """The run function of a method (imported on first use)."""
    try:
        method = METHODS[name]
    except KeyError:
        raise ValueError(f"unknown method {name!r}; known: {', '.join(sorted(METHODS))}") from None
    return method.run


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
