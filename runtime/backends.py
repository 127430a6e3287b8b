"""The executor's backend: a stage's `TaskJob`s trained by `train_task` in the worker pool (`runtime.pool`:
this process, a spawn process pool or Ray), each outcome yielded as it finishes, the workers' progress
reports handed to the driver's callback. A task that raises in a worker stops the run with `TaskFailed`;
one that raises in this process stops it with its own exception.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any

from runtime.pool import LocalPool, Pool
from runtime.train import TaskJob, TaskOutcome, train_task

Progress = Callable[[str, int, float], None]


class TaskFailed(Exception):
    """A task raised inside its worker: a bug, not an interruption."""


class _SinkProgress:
    """A picklable progress callback that puts (task id, interactions, success) into the pool's sink."""

    def __init__(self, sink: Any):
        self.sink = sink

    def __call__(self, vertex_id: str, interactions: int, success: float) -> None:
        self.sink.put_nowait((vertex_id, interactions, success))


def _run_job(job: TaskJob, sink: Any) -> TaskOutcome:
    return train_task(job, _SinkProgress(sink))


class TaskBackend:
    """A pool that trains `TaskJob`s (the module docstring); a `with` block around its use."""

    def __init__(self, pool: Pool):
        self.pool = pool

    def __enter__(self) -> TaskBackend:
        self.pool.__enter__()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.pool.__exit__(*exc)

    def run(self, jobs: Sequence[TaskJob], progress: Progress) -> Iterator[TaskOutcome]:
        for job, outcome, exc in self.pool.run(_run_job, jobs, lambda item: progress(*item)):
            if exc is not None:
                if self.pool.in_process(jobs):
                    raise exc
                detail = repr(exc) if isinstance(self.pool, LocalPool) else str(exc)
                raise TaskFailed(f"task {job.spec.vertex_id!r} failed: {detail}") from exc
            yield outcome
