"""Several `train_task` jobs of one task shape trained side by side in one process, their gradient steps taken
as one batched update: `train_in_lockstep(jobs)`, each job's outcome that of `train_task(job)` alone.

Each job runs its own `runtime.train.training` loop (the loop `train_task` runs: its env, its replay buffer,
its seeded generators; the global torch seed and its network's initialisation happen inside it). The driver
advances every loop, in job order, to the point where its next gradient steps are due (`UpdatesDue`), then
takes the steps: the j-th step of every loop that asked for more than j of them in one
`runtime.batched.batched_update` over those loops' learners, each followed by its loop's
`UpdateSchedule.taken()` (the count, and the target sync when one is due), exactly the order `train_task`
takes them in. A loop that returns has finished (threshold, plateau or budget) and drops out of the batch;
the learners are restacked whenever the set taking a step changes.

The numbers are `train_task`'s to the bit because a batched update is bitwise equal to the single updates
and independent of its companions (`runtime.batched`), and nothing else is shared: the loops interleave
only between their yields, and each reseeds the global torch generator before it draws from it. Where the
learners of a step differ in shape or config, or their shape is one where the batched matmuls round
otherwise (`runtime.batched.bitwise_batchable`), the driver takes that step one learner at a time with
`TDLearner.update`: the same numbers, in one process, without the speed-up.

Time is attributed per job (`LockstepOutcome`): a job's CPU and wall seconds are those of its own loop's
stretches between yields (acting, env steps, sampling, the bookkeeping, its setup and its end) plus, of each
batched update it took part in, 1/m of that update's seconds when m learners took part.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from runtime.batched import StackedBatch, StackedLearners, batched_update, bitwise_batchable
from runtime.bookkeeping import ProgressFn
from runtime.dqn import TDLearner
from runtime.train import TaskJob, TaskOutcome, UpdatesDue, training


@dataclass(frozen=True, slots=True)
class LockstepOutcome:
    outcome: TaskOutcome  # equal to train_task(job)'s (its numbers and its network)
    cpu_time_s: float  # process CPU seconds attributed to this job (module docstring)
    wall_time_s: float  # wall seconds attributed to it, the same way
    batched_updates: int  # of its updates, those taken in a batched update with other learners


def batchable(learners: Sequence[TDLearner]) -> bool:
    """Whether one batched update of these learners gives each the numbers of its own update."""
    first = learners[0]
    return all(lr.online.shapes == first.online.shapes and lr.config == first.config for lr in learners) and (
        bitwise_batchable(first.online.shapes, first.config.batch_size)
    )


class _Clock:
    """CPU and wall seconds attributed to each job."""

    def __init__(self, jobs: int):
        self.cpu, self.wall = [0.0] * jobs, [0.0] * jobs
        self._marks = (0.0, 0.0)

    def start(self) -> None:
        self._marks = (time.process_time(), time.perf_counter())

    def charge(self, jobs: Sequence[int]) -> None:
        """The seconds since `start`, split evenly over `jobs`."""
        cpu, wall = time.process_time() - self._marks[0], time.perf_counter() - self._marks[1]
        for i in jobs:
            self.cpu[i] += cpu / len(jobs)
            self.wall[i] += wall / len(jobs)


def train_in_lockstep(
    jobs: Sequence[TaskJob],
    progress: Sequence[ProgressFn | None] | None = None,
    on_finish: Callable[[int, LockstepOutcome], None] | None = None,
) -> list[LockstepOutcome]:
    """Trains the jobs side by side (module docstring); their outcomes in job order, each also handed to
    `on_finish` (with the job's index) as soon as its loop has returned (its time is final by then)."""
    loops = [training(job, None if progress is None else progress[i]) for i, job in enumerate(jobs)]
    clock = _Clock(len(jobs))
    outcomes: dict[int, LockstepOutcome] = {}
    batched = [0] * len(jobs)
    group: tuple[TDLearner, ...] = ()  # the learners of the last step, and their stack when batchable
    stack: StackedLearners | None = None
    active = list(range(len(jobs)))
    while active:
        requests: list[tuple[int, UpdatesDue]] = []
        for i in active:
            clock.start()
            try:
                requests.append((i, next(loops[i])))
                clock.charge([i])
            except StopIteration as stop:
                clock.charge([i])
                outcomes[i] = LockstepOutcome(stop.value, clock.cpu[i], clock.wall[i], batched[i])
                if on_finish is not None:
                    on_finish(i, outcomes[i])
        active = [i for i, _ in requests]
        for j in range(max((len(due.batches) for _, due in requests), default=0)):
            members = [(i, due) for i, due in requests if len(due.batches) > j]
            learners = tuple(due.schedule.learner for _, due in members)
            clock.start()
            if learners != group:
                group = learners
                stack = StackedLearners(learners) if len(learners) > 1 and batchable(learners) else None
            if stack is not None:
                batched_update(stack, StackedBatch.stack([due.batches[j] for _, due in members]))
                for i, _ in members:
                    batched[i] += 1
            else:
                for learner, (_, due) in zip(learners, members, strict=True):
                    learner.update(due.batches[j])
            for _, due in members:
                due.schedule.taken()
            clock.charge([i for i, _ in members])
    return [outcomes[i] for i in range(len(jobs))]
