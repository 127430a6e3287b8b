"""The worker pool `agcl run` and `agcl bench` run independent jobs in: this process (one worker, or one job),
a spawn-context process pool kept for the pool's lifetime, or Ray tasks; each finished job is yielded with
its value or the exception it raised, in finishing order (`runtime.workers`).

A job function is `fn(job, sink)`; it reports progress with `sink.put_nowait(message)`, and the driver's
`on_message` receives the messages (drained every quarter second; a message a worker cannot send is
dropped: progress is best effort). A job that raises is yielded with its exception, the other jobs go on;
a worker process that dies is `RunInterrupted`. The pool's processes and the manager of its queue ignore
SIGINT and end themselves when the process that started them dies (`worker_init`); leaving the pool's
`with` block on an exception ends them. Every worker runs the pinned kernels (`runtime.kernels`: the spawned
processes import the runtime, Ray workers get `kernels.pinned_env()` as their runtime_env).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import importlib.util
import multiprocessing
import multiprocessing.managers
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from runtime import kernels
from runtime.workers import Finished, finished_futures, finished_refs

JobFn = Callable[[Any, Any], Any]  # fn(job, sink) -> value
PARENT_POLL_S = 0.5


def worker_init(parent: int | None = None) -> None:
    """In each pool worker and the manager: ignore SIGINT (the parent handles Ctrl-C and ends the workers,
    so the user sees one line, not a traceback per worker), and exit when the parent dies (a watchdog thread
    polls os.getppid(): after a kill -9 of the driver the process is re-parented, and it ends itself).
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


class _Direct:
    """A sink that hands messages straight to the driver (jobs run in this process)."""

    def __init__(self, on_message: Callable[[Any], None]):
        self.on_message = on_message

    def put_nowait(self, message: Any) -> None:
        self.on_message(message)


class _BestEffort:
    """A worker's sink: the driver's queue, a message that cannot be put dropped (a full or closed queue
    must not stop a job)."""

    def __init__(self, q: Any):
        self.q = q

    def put_nowait(self, message: Any) -> None:
        with contextlib.suppress(Exception):
            self.q.put_nowait(message)


class LocalPool:
    """A spawn-context process pool of `workers` processes, started on first use; one worker, or one job,
    runs in this process instead."""

    def __init__(self, workers: int):
        self.workers = max(1, workers)
        self._pool: cf.ProcessPoolExecutor | None = None
        self._manager: Any = None
        self._queue: Any = None

    def __enter__(self) -> LocalPool:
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

    def in_process(self, jobs: Sequence[Any]) -> bool:
        """Whether `run` runs these jobs in this process."""
        return self.workers == 1 or len(jobs) == 1

    def _ensure_pool(self) -> None:
        if self._pool is None:
            ctx = multiprocessing.get_context("spawn")
            self._manager = multiprocessing.managers.SyncManager(ctx=ctx)
            self._manager.start(worker_init, (os.getpid(),))
            self._queue = self._manager.Queue()
            self._pool = cf.ProcessPoolExecutor(
                max_workers=self.workers, mp_context=ctx, initializer=worker_init, initargs=(os.getpid(),)
            )

    def run(
        self, fn: JobFn, jobs: Sequence[Any], on_message: Callable[[Any], None]
    ) -> Iterator[Finished[Any]]:
        if self.in_process(jobs):
            sink = _Direct(on_message)
            for job in jobs:
                try:
                    value = fn(job, sink)
                except Exception as exc:
                    yield job, None, exc
                else:
                    yield job, value, None
            return
        self._ensure_pool()
        assert self._pool is not None
        sink = _BestEffort(self._queue)
        yield from finished_futures(
            {self._pool.submit(fn, job, sink): job for job in jobs}, self._queue, on_message
        )


class RayPool:
    """Each job a Ray task of one CPU: `ray.init(address=...)` when an address is given, else a local Ray of
    `workers` CPUs, unless Ray is initialised already (then it is left running)."""

    def __init__(self, address: str | None, workers: int):
        self.address = address
        self.workers = workers
        self._started = False

    def __enter__(self) -> RayPool:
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

    def in_process(self, jobs: Sequence[Any]) -> bool:
        return False

    def run(
        self, fn: JobFn, jobs: Sequence[Any], on_message: Callable[[Any], None]
    ) -> Iterator[Finished[Any]]:
        import ray
        from ray.util.queue import Queue

        q = Queue()
        try:
            remote = ray.remote(num_cpus=1, max_retries=0)(fn)
            sink = _BestEffort(q)
            yield from finished_refs({remote.remote(job, sink): job for job in jobs}, q, on_message)
        finally:
            with contextlib.suppress(Exception):
                q.shutdown()  # also when no task was submitted (finished_refs shuts it down otherwise)


Pool = LocalPool | RayPool


def make_pool(executor: str, workers: int, ray_address: str | None = None) -> Pool:
    if executor == "ray":
        return RayPool(ray_address, workers)
    if executor == "local":
        return LocalPool(workers)
    raise ValueError(f"unknown executor {executor!r} (local or ray)")


def ray_available() -> bool:
    return importlib.util.find_spec("ray") is not None
