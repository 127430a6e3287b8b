"""Running independent benchmark jobs side by side: in this process (one worker), in a spawn process pool, or
as Ray tasks; each finished job is yielded with its value or the exception it raised, in finishing order.

A job function is `fn(job, sink)`; it may report progress with `sink.put_nowait(message)`, and the driver's
`on_message` receives the messages (drained every quarter second). A job that raises is reported, not fatal
(the other jobs go on); a worker process that dies is `RunInterrupted`.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from runtime import kernels
from runtime.workers import finished_futures, finished_refs

Outcome = tuple[Any, Any, BaseException | None]  # (job, value, exception)


class _Direct:
    """A sink that hands messages straight to the driver (jobs run in this process)."""

    def __init__(self, on_message: Callable[[Any], None]):
        self.on_message = on_message

    def put_nowait(self, message: Any) -> None:
        self.on_message(message)


def run_local(
    fn: Callable[[Any, Any], Any], jobs: Sequence[Any], workers: int, on_message: Callable[[Any], None]
) -> Iterator[Outcome]:
    if workers == 1 or len(jobs) == 1:
        sink = _Direct(on_message)
        for job in jobs:
            try:
                yield job, fn(job, sink), None
            except Exception as exc:
                yield job, None, exc
        return
    ctx = multiprocessing.get_context("spawn")
    with ctx.Manager() as manager:
        q = manager.Queue()
        pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx)
        try:
            yield from finished_futures({pool.submit(fn, job, q): job for job in jobs}, q, on_message)
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def ray_available() -> bool:
    import importlib.util

    return importlib.util.find_spec("ray") is not None


def run_ray(
    fn: Callable[[Any, Any], Any], jobs: Sequence[Any], workers: int, on_message: Callable[[Any], None]
) -> Iterator[Outcome]:
    """Each job a Ray task (one CPU); a local Ray of `workers` CPUs unless Ray is already initialised."""
    import ray
    from ray.util.queue import Queue

    started = False
    if not ray.is_initialized():
        ray.init(
            num_cpus=workers,
            include_dashboard=False,
            logging_level="ERROR",
            log_to_driver=False,
            runtime_env={"env_vars": kernels.pinned_env()},
        )
        started = True
    q = Queue()
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(fn)
        yield from finished_refs({remote.remote(job, q): job for job in jobs}, q, on_message)
    finally:
        with contextlib.suppress(Exception):
            q.shutdown()  # also when the tasks were never submitted (finished_refs shuts it down otherwise)
        if started:
            ray.shutdown()
