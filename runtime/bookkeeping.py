"""The books every DQN training loop of the runtime keeps, written once: the update ratio and the log.

`runtime.train.train_task`, QRM, asymmetric self-play and Teacher–Student each act, store and learn in their
own way; around that they keep the same books, and these two classes are those books:

- `UpdateSchedule`: the update ratio. On the loop's clock (its interactions so far), one gradient step per
  `interactions_per_update` interactions after `learning_starts`; all the steps due at once are sampled in
  one gather from the replay buffer (`ReplayBuffer.sample`); the target network is synced every
  `target_update` steps. With `min_buffer`, steps that fall due while the buffer holds fewer transitions
  are skipped, not deferred (self-play's Alice, whose buffer fills slowly, on the run's clock). `run`
  samples the steps due and takes them; `due` only samples them, and `taken` counts each step whose update
  the caller ran (`runtime.lockstep` runs the updates of several loops as one batched call).
- `LearningLog`: what the loop records about the task it learns: the rolling success and episode return over
  the threshold's window of finished episodes, the interactions at which the threshold first held, and the
  learning curve, one `CurvePoint` every `log_every` interactions and at the end (the threshold reached or
  the budget spent), each reported to `progress`.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from agcl_dsl.plan import PlanThreshold
from runtime.dqn import Batch, DQNConfig, ReplayBuffer, TDLearner
from runtime.product import ProductStep

ProgressFn = Callable[[str, int, float], None]  # (task id, interactions so far, rolling success)


@dataclass(frozen=True, slots=True)
class CurvePoint:
    interactions: int
    episodes: int
    success: float  # rolling success over the threshold window
    mean_return: float  # rolling mean episode return (unscaled)
    epsilon: float


def threshold_holds(threshold: PlanThreshold, successes: deque, returns: deque) -> bool:
    """Whether the rolling success (or mean return) over a full window has reached the threshold."""
    if len(successes) < threshold.window:
        return False
    value = np.mean(successes) if threshold.metric == "success" else np.mean(returns)
    return bool(value >= threshold.value)


def rolling_mean(values: deque) -> float:
    """The mean of a rolling window, 0 while it is empty."""
    return float(np.mean(values)) if values else 0.0


class UpdateSchedule:
    """The gradient steps of `learner` on `buffer` that the loop's interactions have made due (module
    docstring); `updates` counts those taken."""

    def __init__(self, learner: TDLearner, buffer: ReplayBuffer, config: DQNConfig, min_buffer: int = 0):
        self.learner, self.buffer, self.config, self.min_buffer = learner, buffer, config, min_buffer
        self.clock = 0  # the gradient steps due so far
        self.updates = 0  # those taken (fewer than the clock only when steps were skipped for min_buffer)

    def run(self, interactions: int, rng: np.random.Generator) -> None:
        """Takes the steps that have fallen due since the last call, at `interactions` interactions."""
        self.take(self.due(interactions, rng))

    def take(self, batches: Sequence[Batch]) -> None:
        """The learner's update on each batch in turn, each counted (`taken`)."""
        for batch in batches:
            self.learner.update(batch)
            self.taken()

    def due(self, interactions: int, rng: np.random.Generator) -> list[Batch]:
        """The batches of the steps that have fallen due since the last call (none when there are none or
        they are skipped), sampled in one gather; each is to be followed by `taken()` once its update ran
        (`run` does both; `runtime.lockstep` runs the updates of several loops in one batched call)."""
        config = self.config
        due = (interactions - config.learning_starts) // config.interactions_per_update
        if due <= self.clock:
            return []
        steps, self.clock = due - self.clock, due
        if self.buffer.size < self.min_buffer:
            return []
        return self.buffer.sample(rng, config.batch_size, steps)  # one gather for all of them

    def taken(self) -> None:
        """Counts one step whose update ran; syncs the target every `target_update` steps."""
        self.updates += 1
        if self.updates % self.config.target_update == 0:
            self.learner.sync_target()


class LearningLog:
    """A task's finished episodes, its threshold and its learning curve (module docstring)."""

    def __init__(
        self,
        threshold: PlanThreshold,
        log_every: int,
        budget: int,
        task_id: str,
        progress: ProgressFn | None = None,
    ):
        self.threshold, self.log_every, self.budget = threshold, log_every, budget
        self.task_id, self.progress = task_id, progress
        self.successes: deque[float] = deque(maxlen=threshold.window)
        self.returns: deque[float] = deque(maxlen=threshold.window)
        self.episodes = 0
        self.reached_at: int | None = None  # interactions when the threshold first held
        self.curve: list[CurvePoint] = []
        self._next_log = 0

    @property
    def reached(self) -> bool:
        return self.reached_at is not None

    @property
    def success(self) -> float:
        return rolling_mean(self.successes)

    @property
    def mean_return(self) -> float:
        return rolling_mean(self.returns)

    def record(self, step: ProductStep, interactions: int) -> None:
        """Adds the episodes that ended in `step`, in sub-env order; the threshold is checked after each."""
        for i in np.flatnonzero(step.done):
            self.episodes += 1
            self.successes.append(float(step.success[i]))
            self.returns.append(float(step.episode_return[i]))
            if self.reached_at is None and threshold_holds(self.threshold, self.successes, self.returns):
                self.reached_at = interactions

    def point(self, interactions: int, eps: float) -> bool:
        """Adds a curve point (and reports it) when one is due; whether it did."""
        if interactions < self._next_log and not self.reached and interactions < self.budget:
            return False
        self.curve.append(CurvePoint(interactions, self.episodes, self.success, self.mean_return, eps))
        self._next_log = interactions + self.log_every
        if self.progress is not None:
            self.progress(self.task_id, interactions, self.success)
        return True
