"""Collecting jobs from worker processes and Ray tasks as they finish, for the worker pool (`runtime.pool`).

`finished_futures` (a `concurrent.futures` process pool) and `finished_refs` (Ray tasks) yield each job with
its value or the exception it raised, in finishing order, and drain the workers' message queue into
`on_message` every `POLL_S` seconds meanwhile. A worker that dies (the pool breaks, a Ray worker or node
dies) is `RunInterrupted`; what a failed job means is the caller's (the executor stops the run with
`TaskFailed`, the benchmark records it and goes on). `finished_refs` cancels the tasks still pending and
shuts the queue down when it ends, however it ends.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
from collections.abc import Callable, Iterator, Mapping
from typing import Any, TypeVar

J = TypeVar("J")  # a job
Finished = tuple[J, Any, BaseException | None]  # (job, value, exception)
POLL_S = 0.25


class RunInterrupted(Exception):
    """The run stopped before the end (a worker died, a write failed); `--resume DIR` continues it."""


def drain(q: Any, on_message: Callable[[Any], None]) -> None:
    """Hands every message waiting in the queue to `on_message`."""
    while True:
        try:
            message = q.get_nowait()
        except Exception:  # queue.Empty, ray.util.queue.Empty, or a queue already shut down
            return
        on_message(message)


def finished_futures(
    futures: Mapping[cf.Future, J], q: Any, on_message: Callable[[Any], None]
) -> Iterator[Finished[J]]:
    """The futures' jobs as they finish (module docstring)."""
    pending = set(futures)
    while pending:
        done, pending = cf.wait(pending, timeout=POLL_S, return_when=cf.FIRST_COMPLETED)
        drain(q, on_message)
        for fut in done:
            try:
                value = fut.result()
            except cf.process.BrokenProcessPool as exc:
                raise RunInterrupted(f"a worker process died ({exc})") from exc
            except Exception as exc:
                yield futures[fut], None, exc
            else:
                yield futures[fut], value, None


def finished_refs(refs: Mapping[Any, J], q: Any, on_message: Callable[[Any], None]) -> Iterator[Finished[J]]:
    """The Ray tasks' jobs as they finish (module docstring)."""
    import ray

    pending = list(refs)
    try:
        while pending:
            done, pending = ray.wait(pending, num_returns=1, timeout=POLL_S)
            drain(q, on_message)
            for ref in done:
                try:
                    value = ray.get(ref)
                except (
                    ray.exceptions.WorkerCrashedError,
                    ray.exceptions.NodeDiedError,
                    ray.exceptions.RaySystemError,
                ) as exc:
                    raise RunInterrupted(f"a Ray worker died ({type(exc).__name__})") from exc
                except ray.exceptions.RayTaskError as exc:
                    yield refs[ref], None, exc
                else:
                    yield refs[ref], value, None
    finally:
        for ref in pending:
            with contextlib.suppress(Exception):
                ray.cancel(ref, force=True)
        with contextlib.suppress(Exception):
            q.shutdown()
