"""Running a plan's curriculum: topological stages, parallel tasks (process pool or Ray), checkpoints, resume.

Order: the plan's stages, a topological order of the curriculum's edges ending with the target alone (as
`agcl_dsl.plan.check_integrity` checks on load); the tasks of one stage are independent and run in parallel. A
task's Q-network starts as Σ β Q* of its sources (`transfer.combine`; one source with β = 1 is a copy) or from
scratch when it has none. A source that missed its threshold (budget spent, or its curve plateaued) with a
final rolling success below `DQNConfig.failed_source_floor` learned nothing worth handing on: it is left out
of that sum and the β of the others are rescaled to the same total (`DQNConfig.drop_failed_sources`); a task
whose sources all failed so starts from scratch. A source that missed its threshold but reached the floor is
handed on. With `DQNConfig.repair_failed_sources`, a source that missed its threshold below the floor is
repaired first (`runtime.repair`: the plan's easier replacement is trained, the source retried from it, and
the network its successors get is the retry's or the replacement's; the repair tasks run after their stage,
are checkpointed and resumed like any task). A Σβ·Q wider than the base width is distilled to it before the
task trains, on the replay states its sources kept (`DQNConfig.distill_before_training`, `distill_states`), so
every task trains a base-width network. Source tasks also stop when their curve plateaus (`runtime.stopping`).

Budgets, with N the run's total budget in interactions (sources included): each source task gets
min(plan.training.source_budget, N / (2·#sources)) — together the sources never take more than half of N —
(with `budget_by_prediction`, the same total split in proportion to plan.json's predicted interactions of
each source) and stops early when plan.training.source_threshold holds or, with a plateau minimum that
`plateau_min_predicted` may raise from the source's prediction, on a plateau; a repair task gets its
source's budget, at most what the sources' half has left; the target gets N minus what the sources (and
repairs) used and stops when plan.training.threshold holds. `scratch=True` trains the target alone with the
whole N.

Seeds: each task's seed is derived from (run seed, vertex id) by SHA-256, never from execution order, so a
stage's tasks may finish in any order and `resume` gives the same numbers as an uninterrupted run. After each
finished task, DIR/checkpoints/<vertex>.pt (network + result) is written atomically (temp file + os.replace),
its sha256 recorded in DIR/run.json first (`runtime.manifest`); a resume retrains a task whose file does
not hash to it.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import dataclasses
import hashlib
import io
import math
import multiprocessing
import multiprocessing.managers
import os
import re
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from agcl_dsl.diagnostics import UserError
from agcl_dsl.files import write_atomic
from agcl_dsl.plan import Plan
from runtime import kernels
from runtime.dqn import DQNConfig, network_from_state, network_state
from runtime.manifest import MANIFEST, record_checkpoint, recorded_digests
from runtime.repair import RepairRecord, needs_repair, reason, repair_ids, replacement_spec, retry_spec
from runtime.shaping import plan_shaping
from runtime.train import CurvePoint, SourceUse, TaskJob, TaskOutcome, TaskResult, TaskSpec, train_task
from runtime.transfer import combine, needs_distillation
from runtime.workers import RunInterrupted, finished_futures, finished_refs

CHECKPOINT_DIR = "checkpoints"


class CurriculumError(UserError):
    """A run whose curriculum cannot go on (checkpoints that do not fit it)."""

    default_code = "E212"
    default_path = "$.curriculum"


class TaskFailed(Exception):
    """A task raised inside its worker: a bug, not an interruption."""


@dataclass(frozen=True, slots=True)
class RunSettings:
    budget: int
    seed: int
    scratch: bool = False
    executor: str = "local"  # "local" | "ray"
    workers: int = 2
    ray_address: str | None = None


def task_seed(seed: int, vertex_id: str) -> int:
    digest = hashlib.sha256(f"{seed}:{vertex_id}".encode()).digest()
    return int.from_bytes(digest[:4], "little")


def task_specs(plan: Plan) -> dict[str, TaskSpec]:
    env = plan.environment
    return {
        v.id: TaskSpec(
            vertex_id=v.id,
            env_id=env.id,
            classes=plan.classes,
            initial=v.initial,
            settings=env.settings,
            dfa=plan.dfa,
            accepting=v.accepting if v.accepting else (v.dfa_node,),
            propositions=plan.propositions,
            observe_dfa_state=plan.observe_dfa_state,
            is_target=v.is_target,
        )
        for v in plan.curriculum.vertices
    }


def stages(plan: Plan, scratch: bool = False) -> tuple[tuple[str, ...], ...]:
    """The plan's stages, as `agclc compile` wrote them (vertex ids sorted within a stage; the last stage is
    the target alone: `agcl_dsl.plan.check_integrity` guarantees a topological order); scratch: the target."""
    return (plan.curriculum.stages[-1],) if scratch else plan.curriculum.stages


def task_budgets(plan: Plan, settings: RunSettings, sources: Sequence[str]) -> int:
    """The per-source budget (see the module docstring)."""
    if not sources:
        return 0
    share = settings.budget // (2 * len(sources))
    given = plan.training.source_budget
    return min(share, given) if given is not None else share


def predictions(plan: Plan, sources: Sequence[str]) -> dict[str, int] | None:
    """Each source's predicted interactions (plan.json's `predicted_interactions`); None unless all have
    one."""
    found = {vid: plan.curriculum.vertex(vid).predicted_interactions for vid in sources}
    if not sources or any(p is None for p in found.values()):
        return None
    return {vid: int(p) for vid, p in found.items() if p is not None}


def source_budgets(
    plan: Plan, settings: RunSettings, sources: Sequence[str], config: DQNConfig
) -> dict[str, int]:
    """Each source's budget: the equal share of `task_budgets`, or with `config.budget_by_prediction` and a
    prediction for every source, the same total (#sources × the share) split in proportion to the
    predictions (rounded down, at least 1, at most plan.training.source_budget)."""
    share = task_budgets(plan, settings, sources)
    predicted = predictions(plan, sources) if config.budget_by_prediction else None
    if predicted is None:
        return {vid: share for vid in sources}
    pool, total, given = share * len(sources), sum(predicted.values()), plan.training.source_budget
    out = {vid: max(1, pool * p // total) for vid, p in predicted.items()}
    return {vid: min(b, given) if given is not None else b for vid, b in out.items()}


def plateau_minimum(plan: Plan, vid: str, config: DQNConfig) -> int:
    """The source's plateau minimum: `plateau_min_interactions`, or with `plateau_min_predicted` = f > 0 and a
    prediction P for it, max(plateau_min_interactions, ⌈f·P⌉)."""
    predicted = plan.curriculum.vertex(vid).predicted_interactions
    if config.plateau_min_predicted <= 0 or predicted is None:
        return config.plateau_min_interactions
    return max(config.plateau_min_interactions, math.ceil(config.plateau_min_predicted * predicted))


# --- checkpoints -------------------------------------------------------------------------------------------


def checkpoint_path(out_dir: Path, vertex_id: str) -> Path:
    safe = re.sub(r"[^A-Za-z0-9_.-]", "_", vertex_id)
    return out_dir / CHECKPOINT_DIR / f"{safe}.pt"


def torch_bytes(obj: Any) -> bytes:
    buf = io.BytesIO()
    torch.save(obj, buf)
    return buf.getvalue()


def atomic_torch_save(obj: Any, path: Path) -> None:
    """torch.save to `path` atomically and durably (`agcl_dsl.files.write_atomic`, the umask's mode)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, torch_bytes(obj), durable=True)


def save_checkpoint(out_dir: Path, outcome: TaskOutcome) -> None:
    """DIR/checkpoints/<vertex>.pt, its sha256 recorded in DIR/run.json before the file is put in place."""
    result = dataclasses.asdict(outcome.result)
    states = None if outcome.states is None else torch.tensor(outcome.states)  # a copy: Ray's are read-only
    data = torch_bytes({"result": result, "network": outcome.network, "states": states})
    record_checkpoint(out_dir, result["vertex_id"], hashlib.sha256(data).hexdigest())
    path = checkpoint_path(out_dir, result["vertex_id"])
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, data, durable=True)


class UnverifiedCheckpoint(Exception):
    """A checkpoint whose bytes do not hash to the sha256 recorded for it, or without one (`str`: what is
    wrong with it, as the warning says it)."""


def verified_bytes(path: Path, digest: str | None) -> bytes:
    """The file's bytes when they hash to `digest`; UnverifiedCheckpoint otherwise."""
    data = path.read_bytes()
    if digest is None:
        raise UnverifiedCheckpoint(f"is not verified ({MANIFEST} records no sha256 for it)")
    if hashlib.sha256(data).hexdigest() != digest:
        raise UnverifiedCheckpoint(
            f"is damaged (its sha256 is not the one {MANIFEST} recorded when it was written)"
        )
    return data


def load_checkpoint(path: Path, data: bytes | None = None) -> TaskOutcome:
    """The outcome a checkpoint holds (read from `data`, the file's bytes, when given)."""
    saved = torch.load(path if data is None else io.BytesIO(data), weights_only=True)
    res = dict(saved["result"])
    res["curve"] = tuple(CurvePoint(**p) for p in res["curve"])
    res["sources"] = tuple(SourceUse(**u) for u in res.get("sources", ()))
    states = saved.get("states")
    return TaskOutcome(TaskResult(**res), saved["network"], None if states is None else states.numpy())


def load_finished(
    out_dir: Path, vertex_ids: Sequence[str], warn: Callable[[str], None] | None = None
) -> dict[str, TaskOutcome]:
    """The checkpointed tasks among `vertex_ids`. A checkpoint whose bytes do not hash to the sha256 that
    DIR/run.json recorded for it (a flipped byte, overwritten weights, truncated, random bytes, another
    task's file), that cannot be read or that holds another task is reported through `warn`, removed, and
    retrained."""
    found = {}
    digests = recorded_digests(out_dir)
    for vid in vertex_ids:
        path = checkpoint_path(out_dir, vid)
        if not path.exists():
            continue
        try:
            outcome = load_checkpoint(path, verified_bytes(path, digests.get(vid)))
            if outcome.result.vertex_id != vid or not isinstance(outcome.network, dict):
                raise ValueError(f"it holds task {outcome.result.vertex_id!r}")
        except Exception as exc:  # any way a damaged file fails to load (pickle, zip, EOF, wrong fields)
            if warn is not None:
                warn(f"checkpoint {path} {_problem(exc)}; task {vid!r} is retrained")
            path.unlink(missing_ok=True)
            continue
        found[vid] = outcome
    return found


def _problem(exc: Exception) -> str:
    """What is wrong with a checkpoint that `exc` kept from loading, as the warning says it."""
    if isinstance(exc, UnverifiedCheckpoint):
        return str(exc)
    return f"is damaged ({type(exc).__name__}: {(str(exc).strip().splitlines() or [''])[0][:120]})"


# --- backends: run a stage's jobs, yield outcomes as they finish --------------------------------------------

Progress = Callable[[str, int, float], None]


class _QueueProgress:
    """A picklable progress callback that forwards to a queue the driver drains."""

    def __init__(self, q: Any):
        self.q = q

    def __call__(self, vertex_id: str, interactions: int, success: float) -> None:
        with contextlib.suppress(Exception):
            self.q.put_nowait((vertex_id, interactions, success))


PARENT_POLL_S = 0.5


def _worker_init(parent: int | None = None) -> None:
    """In each pool worker and the manager: ignore SIGINT (the parent handles Ctrl-C and ends the workers,
    so the user sees one line, not a traceback per worker), and exit when the parent dies (a watchdog thread
    polls os.getppid(): after a kill -9 of `agcl run` the process is re-parented, and it ends itself).
    `parent` is the pid of the process that started the pool: a process whose parent died while it was still
    starting (importing torch takes seconds) is re-parented already when this runs, and ends at once."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if parent is None:
        parent = os.getppid()
    elif os.getppid() != parent:
        os._exit(1)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="agcl-parent-watchdog", daemon=True).start()


def _run_job(job: TaskJob, q: Any) -> TaskOutcome:
    return train_task(job, _QueueProgress(q) if q is not None else None)


class LocalBackend:
    """A spawn-context process pool; one worker runs the jobs in this process instead."""

    def __init__(self, workers: int):
        self.workers = max(1, workers)
        self._pool: cf.ProcessPoolExecutor | None = None
        self._manager: Any = None
        self._queue: Any = None

    def __enter__(self) -> LocalBackend:
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        if self._pool is not None:
            if exc_type is not None:  # Ctrl-C or a failure: the workers ignore SIGINT, so end them
                for proc in list(getattr(self._pool, "_processes", {}).values()):
                    with contextlib.suppress(Exception):
                        proc.terminate()
            self._pool.shutdown(wait=True, cancel_futures=True)
        if self._manager is not None:
            self._manager.shutdown()

    def _ensure_pool(self) -> None:
        if self._pool is None:
            ctx = multiprocessing.get_context("spawn")
            self._manager = multiprocessing.managers.SyncManager(ctx=ctx)
            self._manager.start(_worker_init, (os.getpid(),))
            self._queue = self._manager.Queue()
            self._pool = cf.ProcessPoolExecutor(
                max_workers=self.workers, mp_context=ctx, initializer=_worker_init, initargs=(os.getpid(),)
            )

    def run(self, jobs: Sequence[TaskJob], progress: Progress) -> Iterator[TaskOutcome]:
        if self.workers == 1 or len(jobs) == 1:
            for job in jobs:
                yield train_task(job, progress)
            return
        self._ensure_pool()
        assert self._pool is not None
        futures = {self._pool.submit(_run_job, job, self._queue): job for job in jobs}
        for job, outcome, exc in finished_futures(futures, self._queue, lambda item: progress(*item)):
            if exc is not None:
                raise TaskFailed(f"task {job.spec.vertex_id!r} failed: {exc!r}") from exc
            yield outcome


class RayBackend:
    """Each job is a Ray task; `ray.init(address=...)` when an address is given, else a local 2-CPU Ray."""

    def __init__(self, address: str | None, workers: int):
        self.address = address
        self.workers = workers
        self._started = False

    def __enter__(self) -> RayBackend:
        import ray

        if not ray.is_initialized():
            pinned = {"runtime_env": {"env_vars": kernels.pinned_env()}}  # workers on other machines too
            if self.address:
                ray.init(address=self.address, logging_level="ERROR", log_to_driver=False, **pinned)
            else:
                ray.init(
                    num_cpus=max(1, self.workers),
                    include_dashboard=False,
                    logging_level="ERROR",
                    log_to_driver=False,
                    **pinned,
                )
            self._started = True
        return self

    def __exit__(self, *exc: object) -> None:
        import ray

        if self._started:
            ray.shutdown()

    def run(self, jobs: Sequence[TaskJob], progress: Progress) -> Iterator[TaskOutcome]:
        import ray
        from ray.util.queue import Queue

        q = Queue()
        remote = ray.remote(num_cpus=1, max_retries=0)(_run_job)
        refs = {remote.remote(job, q): job for job in jobs}
        for job, outcome, exc in finished_refs(refs, q, lambda item: progress(*item)):
            if exc is not None:
                raise TaskFailed(f"task {job.spec.vertex_id!r} failed: {exc}") from exc
            yield outcome


def make_backend(settings: RunSettings) -> LocalBackend | RayBackend:
    if settings.executor == "ray":
        return RayBackend(settings.ray_address, settings.workers)
    if settings.executor == "local":
        return LocalBackend(settings.workers)
    raise ValueError(f"unknown executor {settings.executor!r} (local or ray)")


# --- the run -----------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class RunOutcome:
    order: tuple[tuple[str, ...], ...]  # the stages that ran (a stage's repair tasks after its vertices)
    outcomes: dict[str, TaskOutcome]  # every task trained or loaded, repairs included
    resumed: tuple[str, ...]  # vertices loaded from checkpoints, not trained in this invocation
    repairs: tuple[
        RepairRecord, ...
    ] = ()  # `repair_failed_sources`: every repair, in stage and attempt order


@dataclass(frozen=True, slots=True)
class InitialNetwork:
    """What a task starts from: Σ β Q* of the sources it keeps (None: from scratch), how each in-edge was
    used, and the states to distil the sum on when it is wider than the base width (None otherwise)."""

    network: dict[str, Any] | None
    sources: tuple[SourceUse, ...]
    states: np.ndarray | None


def source_weights(
    plan: Plan, vid: str, finished: dict[str, TaskOutcome], drop_failed: bool, floor: float = 0.0
) -> tuple[SourceUse, ...]:
    """The vertex's in-edges (by source id) with the weight each enters Σβ·Q with: a source that missed its
    threshold with a final success below `floor` is dropped (weight 0) when `drop_failed`, and the kept β are
    rescaled to the plan's total."""
    edges = sorted(plan.curriculum.in_edges(vid), key=lambda e: e.src)

    def failed_outright(src: str) -> bool:
        res = finished[src].result
        return not res.reached_threshold and res.final_success < floor

    failed = {e.src for e in edges if drop_failed and failed_outright(e.src)}
    total = sum(e.beta for e in edges)
    kept = sum(e.beta for e in edges if e.src not in failed)
    scale = total / kept if kept > 0 else 1.0
    return tuple(
        SourceUse(e.src, e.beta, 0.0 if e.src in failed else e.beta * scale, e.src in failed) for e in edges
    )


def transfer_init(
    plan: Plan, vid: str, finished: dict[str, TaskOutcome], scratch: bool, config: DQNConfig
) -> InitialNetwork:
    """The vertex's initial network under `config` (see the module docstring)."""
    if scratch or not plan.curriculum.in_edges(vid):
        return InitialNetwork(None, (), None)
    uses = source_weights(plan, vid, finished, config.drop_failed_sources, config.failed_source_floor)
    kept = [u for u in uses if not u.dropped]
    if not kept:
        return InitialNetwork(None, uses, None)
    net = combine([network_from_state(finished[u.vertex_id].network) for u in kept], [u.weight for u in kept])
    states = None
    if config.distill_before_training and needs_distillation(net, config.hidden, 1.0):
        samples = [finished[u.vertex_id].states for u in kept]
        missing = [u.vertex_id for u, sample in zip(kept, samples, strict=True) if sample is None]
        if missing:
            raise CurriculumError(
                f"cannot distil the initial network of {vid!r}: the checkpoints of {missing} hold no replay "
                "states (written by an older agcl); start the run afresh"
            )
        states = np.concatenate(samples)
    return InitialNetwork(network_state(net), uses, states)


def initial_network(
    plan: Plan, vid: str, finished: dict[str, TaskOutcome], scratch: bool
) -> dict[str, Any] | None:
    """Σ β Q* of all the vertex's sources, failed or not (network_state), or None for a task without any."""
    keep_all = DQNConfig(drop_failed_sources=False, distill_before_training=False)
    return transfer_init(plan, vid, finished, scratch, keep_all).network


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
    extra = _repair_task_ids(plan, sources, config)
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

    with make_backend(settings) as backend:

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
                repaired = _repair(plan, todo, config, settings.seed, room, finished, handed, records, train)
            ran.append((*stage, *repaired))
    return RunOutcome(tuple(ran), finished, resumed, tuple(records))


def _repair_task_ids(plan: Plan, sources: Sequence[str], config: DQNConfig) -> list[str]:
    """Every task id a repair could use, checked against the plan's own ids (CurriculumError on a clash)."""
    if not config.repair_failed_sources:
        return []
    ids = [
        rid
        for vid in sources
        for attempt in range(1, config.repairs_per_source + 1)
        for rid in repair_ids(vid, attempt)
    ]
    clash = sorted(set(ids) & {v.id for v in plan.curriculum.vertices})
    if clash:
        raise CurriculumError(
            f"vertex {clash[0]!r} has the id of a repair task; rename it or set repair_failed_sources = false"
        )
    return ids


def _repair(
    plan: Plan,
    failed: list[TaskJob],
    config: DQNConfig,
    seed: int,
    room: Callable[[], int],
    finished: dict[str, TaskOutcome],
    handed: dict[str, TaskOutcome],
    records: list[RepairRecord],
    train: Callable[[list[TaskJob]], None],
) -> list[str]:
    """Repairs the stage's failed sources (`runtime.repair`), attempt by attempt, the replacements of one
    attempt trained together and then their retries; updates `handed` and `records`; returns the task ids
    trained (or loaded), in order. Each repair task gets its source's budget, at most what `room()` leaves
    of the sources' half of the run's budget (handed out in vertex order); one left without any is not
    trained, and its record says so."""
    ran: list[str] = []
    threshold = plan.training.source_threshold
    why = {job.spec.vertex_id: reason(finished[job.spec.vertex_id].result, threshold) for job in failed}

    def budgeted(jobs: list[TaskJob]) -> list[TaskJob]:
        # the room before any of these ran (a resumed run loads some of them): the same budgets either way
        free = room() + sum(
            finished[j.spec.vertex_id].result.interactions for j in jobs if j.spec.vertex_id in finished
        )
        out = []
        for job in jobs:
            budget = min(job.budget, free)
            if job.spec.vertex_id in finished or budget >= job.config.num_envs:
                out.append(dataclasses.replace(job, budget=budget))
                free -= budget
        return out

    for job in failed:
        if not plan.curriculum.vertex(job.spec.vertex_id).repairs:
            vid = job.spec.vertex_id
            records.append(RepairRecord(vid, 1, why[vid], None, None, (), False, None, False, vid))
    pending = [job for job in failed if plan.curriculum.vertex(job.spec.vertex_id).repairs]
    for attempt in range(1, config.repairs_per_source + 1):
        pending = [j for j in pending if len(plan.curriculum.vertex(j.spec.vertex_id).repairs) >= attempt]
        if not pending:
            break
        tried = []
        for job in pending:
            vid = job.spec.vertex_id
            proposal = plan.curriculum.vertex(vid).repairs[attempt - 1]
            rep_id, _ = repair_ids(vid, attempt)
            spec = replacement_spec(job.spec, proposal, rep_id)
            tried.append((job, proposal, dataclasses.replace(job, spec=spec, seed=task_seed(seed, rep_id))))
        reps = budgeted([rep for _, _, rep in tried])
        train(reps)
        ran += [rep.spec.vertex_id for rep in reps]
        retries = []
        for job, _, rep in tried:
            rep_id = rep.spec.vertex_id
            if rep_id in finished and finished[rep_id].result.reached_threshold:
                _, retry_id = repair_ids(job.spec.vertex_id, attempt)
                retries.append(
                    dataclasses.replace(
                        job,
                        spec=retry_spec(job.spec, retry_id),
                        seed=task_seed(seed, retry_id),
                        init=finished[rep_id].network,
                        init_states=None,
                        sources=(SourceUse(rep_id, 1.0, 1.0, False),),
                    )
                )
        retries = budgeted(retries)
        train(retries)
        ran += [r.spec.vertex_id for r in retries]
        still = []
        for job, proposal, rep in tried:
            vid, rep_id = job.spec.vertex_id, rep.spec.vertex_id
            _, retry_id = repair_ids(vid, attempt)
            trained = rep_id in finished
            learned = trained and finished[rep_id].result.reached_threshold
            retried = learned and retry_id in finished
            retry_ok = retried and finished[retry_id].result.reached_threshold
            handed_on = retry_id if retry_ok else rep_id if learned else vid
            records.append(
                RepairRecord(
                    vid,
                    attempt,
                    why[vid] + ("" if trained else "; no budget left for the replacement"),
                    proposal.kind,
                    rep_id if trained else None,
                    proposal.initial,
                    learned,
                    retry_id if retried else None,
                    retry_ok,
                    handed_on,
                )
            )
            handed[vid] = finished[handed_on]
            if trained and not learned:
                still.append(job)
        pending = still
    return ran
