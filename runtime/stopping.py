"""When a task stops: its threshold held, its learning curve plateaued below it, or its budget ran out.

The plateau rule (for source tasks only; `DQNConfig.plateau_*`): let s_1 … s_t be the task's rolling success
at its learning-curve points so far (one point per `log_every` interactions). With W = `plateau_window`, the
curve has plateaued at point t when

- the task has spent at least `plateau_min_interactions` interactions (by default the ε decay's length, so a
  curve measured under heavy exploration never counts), and
- the curve has left the floor: max(s_1 … s_t) ≥ `plateau_min_success` (default 0: always true). A task whose
  first success takes longer than the minimum (a large sparse world) has a flat curve at 0 that is not yet
  learning, not done learning; with a floor > 0 it runs on to its threshold or its budget share instead, and
  the wait is sized by the task's own curve rather than by a count chosen for one world size, and
- more than W points exist, and
- max(s_{t−W+1} … s_t) − max(s_1 … s_{t−W}) < `plateau_min_delta`: over the last W points the best rolling
  success rose by less than δ above the best before them.

Comparing best values, not end points, makes the rule robust to the noise of a rolling rate: a flat curve
that wobbles does not count as rising, and a curve that keeps setting new highs by δ per W points never
plateaus. A source task stopped so has missed its threshold (a task that reached it stops at once).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

StopReason = Literal["threshold", "plateau", "budget"]
STOP_REASONS: tuple[StopReason, ...] = ("threshold", "plateau", "budget")


@dataclass(frozen=True, slots=True)
class PlateauRule:
    window: int  # curve points
    min_delta: float
    min_interactions: int
    min_success: float = 0.0

    def __post_init__(self) -> None:
        if self.window < 1:
            raise ValueError(f"plateau_window must be at least 1 curve point, not {self.window}")
        if self.min_interactions < 0:
            raise ValueError(f"plateau_min_interactions must not be negative, not {self.min_interactions}")


def plateaued(successes: Sequence[float], interactions: int, rule: PlateauRule) -> bool:
    """Whether the curve (rolling success per curve point, oldest first) has plateaued (module docstring)."""
    if interactions < rule.min_interactions or len(successes) <= rule.window:
        return False
    if max(successes) < rule.min_success:  # still on the floor: not begun to learn
        return False
    recent = max(successes[-rule.window :])
    before = max(successes[: -rule.window])
    return recent - before < rule.min_delta


def stop_reason(reached_threshold: bool, plateau: bool) -> StopReason:
    if reached_threshold:
        return "threshold"
    return "plateau" if plateau else "budget"
