"""Running a plan's curriculum: its stages in order, the tasks of one stage in parallel (`runtime.backends`:
this process, a process pool or Ray), each finished task checkpointed (`runtime.checkpoints`), a resumed run
loading the tasks checkpointed already.

What each task is (spec, seed, budget) is `runtime.schedule`'s; what it starts from,
`runtime.transfer_policy`'s. With `DQNConfig.repair_failed_sources`, a source that missed its threshold
below the floor is repaired after its stage (`runtime.repair`: the plan's easier replacement is trained,
the source retried from it, and the network its successors get is the retry's or the replacement's; the
repair tasks are checkpointed and resumed like any task). Source tasks also stop when their curve plateaus
(`runtime.stopping`).

Budgets, with N the run's total budget in interactions: each source task gets its share of half of N
(`runtime.schedule.source_budgets`); a repair task gets its source's budget, at most what the sources' half
has left; the target gets N minus what the sources (and repairs) used and stops when plan.training.threshold
holds. `scratch=True` trains the target alone with the whole N.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from agcl_dsl.plan import Plan
from runtime.backends import Progress, TaskBackend
from runtime.checkpoints import load_finished, save_checkpoint
from runtime.dqn import DQNConfig
from runtime.pool import make_pool
from runtime.repair import RepairRecord, needs_repair, repair_stage, repair_task_ids
from runtime.schedule import plateau_minimum, source_budgets, stages, task_seed, task_specs
from runtime.shaping import plan_shaping
from runtime.train import TaskJob, TaskOutcome, TaskSpec
from runtime.transfer_policy import InitialNetwork, transfer_init
from runtime.workers import RunInterrupted


@dataclass(frozen=True, slots=True)
class RunSettings:
    budget: int
    seed: int
    scratch: bool = False
    executor: str = "local"  # "local" | "ray"
    workers: int = 2
    ray_address: str | None = None


@dataclass(frozen=True, slots=True)
class RunOutcome:
    order: tuple[tuple[str, ...], ...]  # the stages that ran (a stage's repair tasks after its vertices)
    outcomes: dict[str, TaskOutcome]  # every task trained or loaded, repairs included
    resumed: tuple[str, ...]  # vertices loaded from checkpoints, not trained in this invocation
    repairs: tuple[
        RepairRecord, ...
    ] = ()  # `repair_failed_sources`: every repair, in stage and attempt order


def execute(
    plan: Plan,
    out_dir: Path,
    settings: RunSettings,
    config: DQNConfig,
    progress: Progress | None = None,
    on_start: Callable[[TaskJob], None] | None = None,
    on_finish: Callable[[TaskOutcome], None] | None = None,
    resume: bool = False,
    on_warning: Callable[[str], None] | None = None,
) -> RunOutcome:
    """Runs the curriculum; every finished task is checkpointed under out_dir. With `resume`, the tasks
    already checkpointed there are loaded instead of trained (the caller checks that they belong to this
    plan, seed and budget: the CLI keeps DIR/run.json for that; a damaged checkpoint is reported through
    `on_warning` and its task retrained); without it, existing checkpoints are ignored and overwritten.
    With `config.repair_failed_sources`, a source that missed its threshold below `failed_source_floor` is
    repaired after its stage (`runtime.repair`)."""
    order = stages(plan, settings.scratch)
    specs = task_specs(plan)
    sources = [vid for stage in order[:-1] for vid in stage]
    budgets = source_budgets(plan, settings, sources, config)
    all_ids = [vid for stage in order for vid in stage]
    extra = repair_task_ids(plan, sources, config)
    finished = load_finished(out_dir, all_ids + extra, on_warning) if resume else {}
    resumed = tuple(sorted(finished))
    report = progress or (lambda *_: None)
    keeps_states = config.distill_before_training  # sources keep replay states for their successors
    handed: dict[str, TaskOutcome] = {}  # per vertex, the outcome its successors start from
    records: list[RepairRecord] = []
    ran: list[tuple[str, ...]] = []

    def job_for(vid: str, spec: TaskSpec, init: InitialNetwork, budget: int) -> TaskJob:
        threshold = plan.training.threshold if spec.is_target else plan.training.source_threshold
        job_config = config
        if not spec.is_target and config.plateau_min_predicted > 0:
            job_config = dataclasses.replace(
                config, plateau_min_interactions=plateau_minimum(plan, vid, config)
            )
        return TaskJob(
            spec,
            job_config,
            threshold,
            budget,
            task_seed(settings.seed, spec.vertex_id),
            init.network,
            init_states=init.states,
            sources=init.sources,
            stop_on_plateau=config.plateau_stop and not spec.is_target,
            keep_states=config.distill_states if keeps_states and not spec.is_target else 0,
        )

    with TaskBackend(make_pool(settings.executor, settings.workers, settings.ray_address)) as backend:

        def train(jobs: list[TaskJob]) -> None:
            """Trains the jobs not finished yet, checkpointing each outcome."""
            todo = [job for job in jobs if job.spec.vertex_id not in finished]
            for job in todo:
                if on_start is not None:
                    on_start(job)
            for outcome in backend.run(todo, report) if todo else ():
                try:
                    save_checkpoint(out_dir, outcome)
                except OSError as exc:
                    raise RunInterrupted(
                        f"could not write the checkpoint of {outcome.result.vertex_id!r}: {exc}"
                    ) from exc
                finished[outcome.result.vertex_id] = outcome
                if on_finish is not None:
                    on_finish(outcome)

        def room() -> int:
            """What the sources' half of the budget has left once the tasks so far and the sources of
            the stages not yet run (their budgets) are paid for."""
            spent = sum(o.result.interactions for key, o in finished.items() if not specs_of(key).is_target)
            return max(0, settings.budget // 2 - spent - sum(budgets[v] for v in sources if v not in handed))

        def specs_of(key: str) -> TaskSpec:
            return specs[key] if key in specs else specs[key.rsplit(".", 1)[0]]

        for stage in order:
            jobs = []
            for vid in stage:
                spec = dataclasses.replace(specs[vid], shaping=plan_shaping(plan, config.gamma))
                if spec.is_target:
                    used = sum(o.result.interactions for key, o in finished.items() if key not in stage)
                    budget = max(0, settings.budget - used)
                else:
                    budget = budgets[vid]
                jobs.append(
                    job_for(vid, spec, transfer_init(plan, vid, handed, settings.scratch, config), budget)
                )
            train(jobs)
            handed.update({vid: finished[vid] for vid in stage})
            repaired: list[str] = []
            if config.repair_failed_sources and not settings.scratch:
                floor = config.failed_source_floor
                todo = [job for job in jobs if needs_repair(finished[job.spec.vertex_id].result, floor)]
                repaired = repair_stage(
                    plan, todo, config, settings.seed, room, finished, handed, records, train
                )
            ran.append((*stage, *repaired))
    return RunOutcome(tuple(ran), finished, resumed, tuple(records))
