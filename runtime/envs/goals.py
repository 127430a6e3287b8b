"""`HindsightGoal`: how an env's goal can be moved in hindsight, the declaration `runtime.hindsight` reads.

An env whose goal is a point it observes (the Panda's place goal: the goal's position relative to the
gripper, three columns of every observation) declares a `hindsight_goal` and reports, per step, the point the
step *achieved* relative to the episode's goal (`EnvStep.achieved`: where a cube was let go on the table,
minus the goal; NaN where nothing was). A goal g (in the same frame, relative to the episode's goal) then
fires the goal's event at every step whose achieved point lies within `tolerance` of g over the first `dims`
coordinates, exactly the env's own test with its goal moved by g; and the observations of an episode with
its goal moved by g are its observations with g added to the goal columns (the goal minus the gripper).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, slots=True)
class HindsightGoal:
    """A movable goal: its observation columns [start, stop), its event and its test (module docstring)."""

    start: int  # the first observation column of the goal relative to the agent
    stop: int
    event: int  # the env event (index into event_names) the goal fires
    tolerance: float  # an achieved point within this distance of the goal fires it
    dims: int  # the leading coordinates the distance is measured over (the Panda: 2, horizontal)

    def fires(self, achieved: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """Per row of `achieved` (T, G), whether it fires the goal `goal` (G,); NaN rows never do."""
        offset = achieved[:, : self.dims] - goal[None, : self.dims]
        with np.errstate(invalid="ignore"):
            return np.linalg.norm(offset, axis=1) <= self.tolerance
