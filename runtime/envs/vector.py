"""`CraftingVecEnv`: many crafting worlds stepped at once as numpy arrays (what training uses).

Same dynamics, observation and seeding as `CraftingEnv` (sub-env i seeded from (seed, i)); state is held as
arrays over the envs (grids (N, H, W), positions, headings, inventories, step counters) and the 8 beams of all
envs are cast together, one cell per iteration. No auto-reset: the caller resets finished envs with
`reset_where`. Arrays returned by `reset`, `reset_where` and `step` are fresh and never modified afterwards.

`snapshot()` copies every sub-env's full state (grid, pose, inventory, step count) and `restore_where(mask,
snapshot)` puts the masked sub-envs back in it: the observation is the one they had, and stepping on gives
exactly what stepping from the snapshot's moment gave (the dynamics are deterministic; only resets draw from
the generators, which a restore leaves where they are). Asymmetric self-play uses it to start Bob where
Alice started; its match rule is `runtime.envs.snapshot.InventoryGoal` (the same inventory counts).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from agcl_dsl.environments import CRAFTING_ID, ENVIRONMENTS
from agcl_dsl.layout import NUM_BEAMS, WorldSpec
from runtime.envs.base import EnvStep, VecEnvBase
from runtime.envs.batch import checked_actions
from runtime.envs.world import (
    BEAM_DX,
    BEAM_DY,
    BREAK,
    CRAFT,
    EMPTY,
    FORWARD,
    HEADING_DX,
    HEADING_DY,
    NUM_ACTIONS,
    CraftingVec,
    World,
    beam_values,
    sample_world,
)

TURN = np.array([0, -1, 1, 0, 0], dtype=np.int64)  # heading change per action
BEAMS = np.arange(NUM_BEAMS, dtype=np.int64)


@dataclass(frozen=True, slots=True)
class CraftingSnapshot:
    """The full state of every sub-env of a `CraftingVecEnv` at one moment (copies, never modified)."""

    grid: np.ndarray  # (N, H, W) int8
    x: np.ndarray  # (N,) int64
    y: np.ndarray  # (N,) int64
    heading: np.ndarray  # (N,) int64
    inventory: np.ndarray  # (N, number of inventory classes) int32
    t: np.ndarray  # (N,) int64: steps since the sub-env's last reset
    started: np.ndarray  # (N,) bool: whether the sub-env had been reset (a state to restore) at all

    def world(self, i: int) -> World:
        """Sub-env i's world (layout, pose, inventory), for `CraftingEnv.reset(options={"world": w})`."""
        return World(
            self.grid[i].copy(),
            int(self.x[i]),
            int(self.y[i]),
            int(self.heading[i]),
            tuple(int(v) for v in self.inventory[i]),
        )


class CraftingVecEnv(CraftingVec, VecEnvBase[CraftingSnapshot]):
    """Many crafting gridworlds stepped together (module docstring); built as `VecEnvBase` says."""

    num_actions = NUM_ACTIONS
    catalogue = ENVIRONMENTS[CRAFTING_ID]
    spec_class = WorldSpec
    snapshot_class = CraftingSnapshot
    spec: WorldSpec

    def _allocate_world(self) -> None:
        layout = self.layout
        n, h, w = self.num_envs, self.spec.height, self.spec.width
        self._beam_value = beam_values(layout.beam_encoding, w, h)
        self._grid = np.zeros((n, h, w), dtype=np.int8)
        self._flat = self._grid.reshape(-1)  # a view: beams index cells as i*H*W + y*W + x
        self._x = np.zeros(n, dtype=np.int64)
        self._y = np.zeros(n, dtype=np.int64)
        self._heading = np.zeros(n, dtype=np.int64)

    def _sample(self, rng: np.random.Generator) -> World:
        return sample_world(rng, self.spec)

    def _put(self, i: int, world: World) -> None:
        self._grid[i] = world.grid
        self._x[i], self._y[i], self._heading[i] = world.x, world.y, world.heading
        self._inventory[i] = world.inventory
        self._t[i] = 0
        self._started[i] = True

    def step(self, actions: np.ndarray) -> EnvStep:
        a = checked_actions(actions, NUM_ACTIONS, self._started)
        fx = self._x + HEADING_DX[self._heading]
        fy = self._y + HEADING_DY[self._heading]
        ahead = self._grid[self._all, fy, fx]
        move = (a == FORWARD) & (ahead == EMPTY)
        self._x = np.where(move, fx, self._x)
        self._y = np.where(move, fy, self._y)
        self._heading = (self._heading + TURN[a]) & 3
        event = np.full(self.num_envs, -1, dtype=np.int16)
        broken = self._rules.act(ahead, a == BREAK, a == CRAFT, self._inventory, event)
        self._grid[broken, fy[broken], fx[broken]] = EMPTY
        return self._stepped(event)

    def _observe(self, idx: np.ndarray) -> np.ndarray:
        """Observations of the envs `idx`: the 8 beams cast together, then the inventory counts."""
        h, w = self.spec.height, self.spec.width
        direction = (2 * self._heading[idx, None] + BEAMS[None, :]) & 7  # (n, 8)
        stride = BEAM_DY[direction] * w + BEAM_DX[direction]
        pos = (idx * (h * w) + self._y[idx] * w + self._x[idx])[:, None] + stride
        code = self._flat[pos]
        steps = np.ones(pos.shape, dtype=np.int64)
        open_ = code == EMPTY
        while open_.any():  # walls on the border stop every beam before it leaves its grid
            pos += stride * open_  # a beam that has hit stays on the cell it hit
            steps += open_
            code = self._flat[pos]
            open_ = code == EMPTY
        return self.layout.observation(code, self._beam_value[direction, steps], self._inventory[idx])
