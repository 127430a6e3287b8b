"""`agcl bench`: an experiment's jobs run fairly and resumably, then its report.

Fair: every method of a task gets the same env id, env settings and DQN options (the plans of one file, see
`agcl.bench.plans`), the same seeds and the same budget, and each job is one single-process run
(`RunSettings(workers=1)`, the method's own seed derivation), so the numbers do not depend on `--workers` or
the executor. Resumable: a finished job leaves DIR/runs/<task>/<method>/seed-<s>/result.json (written
atomically); a rerun with the same DIR skips it when its plan sha256 and budget match, and refuses (a
`BenchError`, exit 2) when they do not. A job stopped part-way restarts from its beginning (the methods
overwrite their checkpoints). Everything is checked (experiment, methods, plans, stored results) before
anything is written.

With `batch_seeds` K > 1 (`--batch-seeds`), a worker takes the seeds of a single-task method's cell
(`runtime.baselines.SINGLE_TASK`) K at a time and trains them in lockstep, updates batched
(`runtime.lockstep`; `bench_units`, `run_seeds`): each seed's numbers and run folder are its unbatched run's,
its result.json adds a `lockstep` entry, and its times are its share of the batch (`LOCKSTEP_TIME`). A batch
that raises fails all its seeds (those already finished keep their run files).
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from agcl.bench.experiment import Experiment, ExperimentError, load_experiment
from agcl.bench.plans import Job, PlanCheckError, build_jobs
from agcl.bench.report import Run, json_safe, write_report
from agcl_dsl import typedjson
from agcl_dsl.diagnostics import UserError
from runtime import kernels

if TYPE_CHECKING:
    from agcl_dsl.plan import Plan
    from runtime.dqn import DQNConfig
    from runtime.executor import RunSettings

RUN_RESULT = "result.json"
RUN_SCHEMA = "agcl-bench-run/1"
EXECUTORS = ("local", "ray")


class BenchError(UserError):
    """Bad input: an unknown experiment, method or task, a bad option, a plan that fails, a mismatched DIR."""

    default_code = "E220"


class JobsFailed(Exception):
    """Some jobs raised (a bug in a method); the others finished and are kept."""


@dataclass(frozen=True, slots=True)
class BenchOptions:
    experiment: str
    seeds: int | None = None  # None: the experiment's
    budget: int | None = None  # None: each task's
    methods: tuple[str, ...] | None = None
    tasks: tuple[str, ...] | None = None
    workers: int = 2
    executor: str = "local"
    out: Path | None = None  # None: runs/bench/<experiment>
    dqn: tuple[tuple[str, Any], ...] = ()  # DQN options over the experiment's `[dqn]` (`--set`)
    batch_seeds: int = 1  # seeds of a single-task method trained together in one worker (runtime.lockstep)


@dataclass(frozen=True, slots=True)
class Prepared:
    experiment: Experiment
    out_dir: Path
    jobs: tuple[Job, ...]
    stored: dict[tuple[str, str, int], Run]  # jobs finished by an earlier invocation


def prepare(opts: BenchOptions) -> Prepared:
    """Every check, nothing written; raises BenchError."""
    from runtime.baselines import METHODS

    try:
        exp = load_experiment(opts.experiment)
    except ExperimentError as exc:
        raise BenchError(str(exc)) from None
    if opts.dqn:
        exp = dataclasses.replace(exp, dqn=tuple(sorted({**dict(exp.dqn), **dict(opts.dqn)}.items())))
    for name, value in (
        ("--seeds", opts.seeds),
        ("--budget", opts.budget),
        ("--workers", opts.workers),
        ("--batch-seeds", opts.batch_seeds),
    ):
        if value is not None and value < 1:
            raise BenchError(f"{name} must be a positive number")
    if opts.executor not in EXECUTORS:
        raise BenchError(f"unknown executor {opts.executor!r} (local or ray)")
    if opts.executor == "ray":
        from runtime.pool import ray_available

        if not ray_available():
            raise BenchError("--executor ray needs Ray: pip install 'agcl[ray]' (or use --executor local)")
    methods = _subset("method", opts.methods, exp.methods, exp.name)
    missing = [m for m in methods if m not in METHODS]
    if missing:
        raise BenchError(
            f"method(s) {', '.join(missing)} of experiment {exp.name!r} are not available; known methods: "
            f"{', '.join(sorted(METHODS))} (choose some with --methods)"
        )
    task_names = _subset("task", opts.tasks, tuple(t.name for t in exp.tasks), exp.name)
    tasks = tuple(exp.task(n) for n in task_names)
    out_dir = opts.out if opts.out is not None else Path("runs") / "bench" / exp.name
    if out_dir.exists() and not out_dir.is_dir():
        raise BenchError(f"{out_dir} exists and is not a directory")
    try:
        jobs = tuple(build_jobs(exp, tasks, methods, opts.seeds or exp.seeds, opts.budget))
    except PlanCheckError as exc:
        raise BenchError(str(exc)) from None
    stored, mismatched = {}, []
    for job in jobs:
        found = stored_run(out_dir, job)
        if isinstance(found, Run):
            stored[job.key] = found
        elif found is not None:
            mismatched.append(f"{job.run_dir}: {found}")
    if mismatched:
        shown = "; ".join(mismatched[:4]) + (
            f"; and {len(mismatched) - 4} more" if len(mismatched) > 4 else ""
        )
        raise BenchError(
            f"{out_dir} holds runs made differently: {shown}. Rerun with the same budget and task files, "
            f"give another --out DIR, or delete those runs' {RUN_RESULT} to redo them"
        )
    return Prepared(exp, out_dir, jobs, stored)


def _subset(what: str, given: tuple[str, ...] | None, known: tuple[str, ...], exp: str) -> tuple[str, ...]:
    if given is None:
        return known
    unknown = [g for g in given if g not in known]
    if unknown or not given:
        raise BenchError(
            f"{what}(s) {', '.join(unknown) or '(none)'} not in experiment {exp!r}; "
            f"it has: {', '.join(known)}"
        )
    return tuple(k for k in known if k in given)  # the experiment's order


def stored_run(out_dir: Path, job: Job) -> Run | str | None:
    """The finished run of this job, None when there is none, or why the stored one does not match."""
    path = out_dir / job.run_dir / RUN_RESULT
    if not path.exists():
        return None
    try:
        doc = json.loads(path.read_text())
        run = run_from_document(job.task, doc, str(job.plan.path))
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
        return f"unreadable {RUN_RESULT} ({exc})"
    if doc.get("plan_sha256") != job.plan.sha256:
        return "another plan (the task file, the experiment's options or the compiler changed)"
    if doc.get("budget") != job.budget:
        return f"budget {doc.get('budget')} instead of {job.budget}"
    return run


def run_from_document(task: str, doc: dict[str, Any], plan: str) -> Run:
    """A run file's run, with the commit and kernels it trained with (absent from older run files)."""
    platform = doc.get("platform") or {}
    return Run(
        task,
        result_from_json(doc["result"]),
        doc.get("noise_seed"),
        plan,
        platform.get("source_commit"),
        (platform.get("kernels") or {}).get("fingerprint"),
    )


def result_from_json(data: dict[str, Any]) -> Any:
    from runtime.baselines import MethodResult

    fields = {f.name for f in dataclasses.fields(MethodResult)}
    values = {k: v for k, v in data.items() if k in fields}
    values["curve"] = tuple((int(x), float(y)) for x, y in data["curve"])
    return MethodResult(**values)


def run_document(job: Job, result: Any) -> dict[str, Any]:
    return json_safe(
        {
            "schema": RUN_SCHEMA,
            "task": job.task,
            "method": job.method,
            "seed": job.seed,
            "budget": job.budget,
            "plan": str(job.plan.path),
            "plan_sha256": job.plan.sha256,
            "noise_seed": job.noise_seed,
            "result": dataclasses.asdict(result),
            "platform": typedjson.encode(kernels.platform()),  # of the process that trained
        }
    )


class _Forward:
    """The method's progress callback: (job key, task id, interactions, success) to the driver's sink."""

    def __init__(self, sink: Any, key: tuple[str, str, int]):
        self.sink, self.key = sink, key

    def __call__(self, task_id: str | None, interactions: int, success: float) -> None:
        # progress is best effort: a full or closed queue must not stop training
        with contextlib.suppress(Exception):
            self.sink.put_nowait((self.key, task_id, interactions, success))


def _inputs(spec: Job, out_dir: Path) -> tuple[Plan, DQNConfig, RunSettings, Path]:
    """What the runner hands a job's method: its plan, the plan's DQN config, its settings, its folder."""
    from agcl_dsl.plan import load_plan
    from runtime.dqn import DQNConfig
    from runtime.executor import RunSettings

    plan = load_plan(out_dir / spec.plan.path)
    config = DQNConfig.from_options(dict(plan.training.options))
    return plan, config, RunSettings(budget=spec.budget, seed=spec.seed, workers=1), out_dir / spec.run_dir


def _write(spec: Job, run_dir: Path, result: Any, lockstep: dict[str, Any] | None = None) -> dict[str, Any]:
    from runtime.results import atomic_write_text

    doc = run_document(spec, result)
    if lockstep is not None:
        doc["lockstep"] = lockstep
    atomic_write_text(run_dir / RUN_RESULT, json.dumps(doc, indent=2, sort_keys=True, allow_nan=False) + "\n")
    return doc


def run_job(job: tuple[Job, Path], sink: Any) -> dict[str, Any]:
    """One job, in a worker: the method on its plan, then DIR/runs/.../result.json."""
    from runtime.baselines import run_method

    spec, out_dir = job
    plan, config, settings, run_dir = _inputs(spec, out_dir)
    progress = _Forward(sink, spec.key)
    progress(None, 0, 0.0)  # the job has begun: its bar appears
    result = run_method(spec.method, plan, run_dir, settings, config, progress)
    return _write(spec, run_dir, result)


LOCKSTEP_TIME = (
    "cpu_time_s and wall_time_s: the run's own share of a lockstep batch (runtime.lockstep): its own loop's "
    "seconds, reading its plan, building its job and its result, and 1/m of each batched update of m "
    "learners it took part in"
)


def run_seeds(jobs: tuple[Job, ...], out_dir: Path, sink: Any) -> list[dict[str, Any]]:
    """Seeds of one single-task method (`runtime.baselines.SINGLE_TASK`), in a worker: their jobs trained
    side by side, updates batched (`runtime.lockstep`), each run's result.json the one `run_job` writes
    (written as soon as the run finishes), its times its own share (`LOCKSTEP_TIME`) and a `lockstep` entry
    saying so."""
    import time

    from runtime.baselines import single_task
    from runtime.lockstep import LockstepOutcome, train_in_lockstep

    method = single_task(jobs[0].method)
    seeds = [spec.seed for spec in jobs]
    prepared, task_jobs, progress = [], [], []
    for spec in jobs:
        cpu, wall = time.process_time(), time.perf_counter()
        plan, config, settings, run_dir = _inputs(spec, out_dir)
        progress.append(_Forward(sink, spec.key))
        progress[-1](None, 0, 0.0)  # the job has begun: its bar appears
        task_jobs.append(method.job(plan, settings, config))
        prepared.append((spec, settings, run_dir, time.process_time() - cpu, time.perf_counter() - wall))
    docs: dict[int, dict[str, Any]] = {}

    def finish(i: int, trained: LockstepOutcome) -> None:
        spec, settings, run_dir, job_cpu, job_wall = prepared[i]  # reading its plan, building its job
        cpu, wall = time.process_time(), time.perf_counter()
        result = method.result(run_dir, trained.outcome, settings)  # its checkpoint, its MethodResult
        result = dataclasses.replace(
            result,
            method=spec.method,
            cpu_time_s=job_cpu + trained.cpu_time_s + time.process_time() - cpu,
            wall_time_s=job_wall + trained.wall_time_s + time.perf_counter() - wall,
        )
        entry = {"seeds": seeds, "batched_updates": trained.batched_updates, "time": LOCKSTEP_TIME}
        docs[i] = _write(spec, run_dir, result, entry)

    train_in_lockstep(task_jobs, progress, finish)
    return [docs[i] for i in range(len(jobs))]


def run_unit(unit: tuple[tuple[Job, ...], Path], sink: Any) -> list[dict[str, Any]]:
    """A worker's unit (`bench_units`): one job (`run_job`) or seeds of one cell in lockstep (`run_seeds`)."""
    jobs, out_dir = unit
    if len(jobs) == 1:
        return [run_job((jobs[0], out_dir), sink)]
    return run_seeds(jobs, out_dir, sink)


def bench_units(jobs: Sequence[Job], batch_seeds: int) -> list[tuple[Job, ...]]:
    """The jobs as the workers take them: the seeds of a single-task method's cell (task, method) up to
    `batch_seeds` at a time, in job order, each other job alone (every job alone at batch_seeds 1)."""
    from runtime.baselines import SINGLE_TASK

    units: list[list[Job]] = []
    open_cells: dict[tuple[str, str], list[Job]] = {}
    for job in jobs:
        if batch_seeds == 1 or job.method not in SINGLE_TASK:
            units.append([job])
            continue
        cell = open_cells.get((job.task, job.method))
        if cell is None or len(cell) == batch_seeds:
            cell = open_cells[(job.task, job.method)] = []
            units.append(cell)
        cell.append(job)
    return [tuple(unit) for unit in units]


def settings_document(prep: Prepared) -> dict[str, Any]:
    """The experiment's settings for results.json: per task the env and the DQN every method shared."""
    from agcl_dsl.plan import load_plan
    from runtime.dqn import DQNConfig

    exp = prep.experiment
    tasks, seen = [], set()
    for job in prep.jobs:
        if job.task in seen:
            continue
        seen.add(job.task)
        plan = load_plan(prep.out_dir / job.plan.path)
        tasks.append(
            {
                "name": job.task,
                "file": str(exp.task(job.task).file),
                "budget": job.budget,
                "env_id": plan.environment.id,
                "env_settings": dict(plan.environment.settings),
                "dqn": dataclasses.asdict(DQNConfig.from_options(dict(plan.training.options))),
                "threshold": dataclasses.asdict(plan.training.threshold),
                "source_threshold": dataclasses.asdict(plan.training.source_threshold),
            }
        )
    return {
        "experiment": exp.name,
        "experiment_file": str(exp.path.resolve()),
        "description": exp.description,
        "methods": list(dict.fromkeys(j.method for j in prep.jobs)),
        "seeds": sorted({j.seed for j in prep.jobs}),
        "noise_seed": exp.noise_seed,
        "dqn_overrides": dict(exp.dqn),
        "tasks": tasks,
        "platform": typedjson.encode(kernels.platform()),  # the driver's; each run file has its worker's
    }


def execute_bench(
    prep: Prepared,
    workers: int,
    executor: str,
    display: Any,
    on_error: Callable[[Job, str], None],
    batch_seeds: int = 1,
) -> tuple[list[Run], int]:
    """Writes the plans, runs the jobs not yet finished (`bench_units`); returns every run (job order) and
    how many ran."""
    from runtime.pool import make_pool
    from runtime.results import atomic_write_text

    for plan in {job.plan.path: job.plan for job in prep.jobs}.values():
        atomic_write_text(prep.out_dir / plan.path, plan.text)
    todo = [job for job in prep.jobs if job.key not in prep.stored]
    units = [(unit, prep.out_dir) for unit in bench_units(todo, batch_seeds)]
    display.begin(len(prep.jobs), len(prep.jobs) - len(todo))
    runs = dict(prep.stored)
    failed = []
    with make_pool(executor, workers) as pool:
        for (unit, _), docs, exc in pool.run(run_unit, units, display.message):
            for i, job in enumerate(unit):
                display.finish(job.key)
                if exc is not None:
                    failed.append(job)
                    if i == 0:
                        on_error(job, "".join(traceback.format_exception(exc)))
                    continue
                runs[job.key] = run_from_document(job.task, docs[i], docs[i]["plan"])
    if failed:
        names = ", ".join(f"{j.task}/{j.method}/seed-{j.seed}" for j in failed)
        raise JobsFailed(f"{len(failed)} run(s) failed: {names}; the others are kept in {prep.out_dir}")
    return [runs[job.key] for job in prep.jobs], len(todo)


def report(prep: Prepared, runs: list[Run]) -> tuple[str, list[Any]]:
    """results.json, table.md and curves.png in DIR; returns the table and the comparisons."""
    settings = settings_document(prep)
    return write_report(prep.out_dir, settings, runs, {t["name"]: t for t in settings["tasks"]})
