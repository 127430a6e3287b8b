"""The Crafter-Turtlebot task's rules for any robot body: state, actions, events, observation encoding.

One class, `CraftingRobotVecEnv`, holds what both Turtlebot worlds share — the scene sampling
(`runtime.envs.continuous.sample_scene`), the pose, inventory and object state as arrays over sub-envs, the
action semantics, the break/craft rules (`Rules`, as on the grid) and the beam encoding — so the PyBullet
world (`runtime.envs.bullet_turtlebot`) and the fast kinematic surrogate (`runtime.envs.turtlebot`) differ
only in four geometric queries, the hooks:

- `_collides(new_pos, moving)`: whether the robot disc at `new_pos` would overlap a wall or a present object;
- `_in_reach(acting)`: which present objects have their surface within `REACH` of the robot's (rows where
  `acting` is false may be left False);
- `_cast(idx, angles)`: the first hit of each beam (distance from the robot's centre, object index or −1);
- `_sync(idx)`: after the state of sub-envs `idx` changed (pose, removed objects, a new scene: `_fresh[i]` is
  true then — a reset, a loaded scene or a restore — and is cleared once `_sync` has seen it).

Actions (6): forward / backward `STEP` m, rotate left / right `TURN`, break, craft. A move whose end pose
collides is not made. Break and craft act on the nearest object in reach whose direction is within `FACING` of
the heading: break collects it when its class is collectable ("collect <class>"), craft needs the craft
station and the recipe ("craft"). Beams: 8 rays at π/4 steps clockwise from the heading; the slot of the
first thing hit holds STEP / (gap + STEP), gap = the free distance between the robot's surface and the hit
(`beam_encoding = "paper"`: distance / diagonal). Inventory counts follow the beams.

`snapshot()` / `restore_where(mask, snapshot)` save and restore every sub-env's state (objects, pose,
inventory, step count; `RobotSnapshot`), here once for both worlds: a restore puts the arrays back and marks
the sub-envs fresh, so the PyBullet world re-places its bodies. Asymmetric self-play's match rule is the
crafting one (`runtime.envs.snapshot.InventoryGoal`: the same inventory counts).
"""

from __future__ import annotations

import math
from abc import abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from agcl_dsl.environments import ENVIRONMENTS, TURTLEBOT_ID
from agcl_dsl.layout import NUM_BEAMS, CraftingLayout
from agcl_dsl.plan import PlanClass
from runtime.envs.base import EnvStep, VecEnvBase
from runtime.envs.batch import checked_actions
from runtime.envs.continuous import FACING, ROBOT_RADIUS, STEP, TURN, Scene, SceneSpec, sample_scene
from runtime.envs.gym_form import OneEnv
from runtime.envs.world import CraftingVec

FORWARD, BACKWARD, LEFT, RIGHT, BREAK, CRAFT = range(6)
NUM_ACTIONS = 6
ACTION_NAMES = ("forward", "backward", "left", "right", "break", "craft")
BEAM_OFFSETS = -np.arange(NUM_BEAMS) * (math.pi / 4)  # clockwise from the heading
TWO_PI = 2 * math.pi


@dataclass(frozen=True, slots=True)
class RobotSnapshot:
    """The full state of every sub-env of a `CraftingRobotVecEnv` at one moment (copies, never modified)."""

    centres: np.ndarray  # (N, objects, 2)
    present: np.ndarray  # (N, objects) bool
    pos: np.ndarray  # (N, 2)
    heading: np.ndarray  # (N,)
    inventory: np.ndarray  # (N, number of inventory classes) int32
    t: np.ndarray  # (N,) int64: steps since the sub-env's last reset
    started: np.ndarray  # (N,) bool: whether the sub-env had been reset (a state to restore) at all


class CraftingRobotVecEnv(CraftingVec, VecEnvBase[RobotSnapshot]):
    """Many Turtlebot crafting worlds stepped together; subclasses supply the geometry (module docstring)."""

    num_actions = NUM_ACTIONS
    catalogue = ENVIRONMENTS[TURTLEBOT_ID]  # the surrogate's defaults too (a test checks)
    spec_class = SceneSpec
    snapshot_class = RobotSnapshot
    spec: SceneSpec

    def _allocate_world(self) -> None:
        n, k = self.num_envs, len(self.spec.codes)
        self._codes = np.array(self.spec.codes, dtype=np.int64)
        self._centres = np.zeros((n, k, 2))
        self._present = np.zeros((n, k), dtype=bool)
        self._pos = np.zeros((n, 2))
        self._heading = np.zeros(n)
        self._fresh = np.zeros(n, dtype=bool)

    # Geometry hooks (see the module docstring).
    @abstractmethod
    def _collides(self, new_pos: np.ndarray, moving: np.ndarray) -> np.ndarray: ...

    @abstractmethod
    def _in_reach(self, acting: np.ndarray) -> np.ndarray: ...

    @abstractmethod
    def _cast(self, idx: np.ndarray, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...

    def _sync(self, idx: np.ndarray) -> None:
        """Subclasses holding their own copy of the scene (a physics world) update it here."""

    def load_scene(self, i: int, scene: Scene) -> np.ndarray:
        """Put sub-env i in `scene` (a reset to a given state; `reset_where` samples one); the full obs."""
        if scene.positions.shape != self._centres.shape[1:]:
            raise ValueError(f"scene has {len(scene.positions)} objects, the task {len(self.spec.codes)}")
        self._put(i, scene)
        return self._refresh(np.array([i]))

    def _sample(self, rng: np.random.Generator) -> Scene:
        return sample_scene(rng, self.spec)

    def _put(self, i: int, scene: Scene) -> None:
        self._centres[i] = scene.positions
        self._present[i] = True
        self._pos[i] = scene.x, scene.y
        self._heading[i] = scene.heading % TWO_PI
        self._inventory[i] = scene.inventory
        self._t[i] = 0
        self._started[i] = True
        self._fresh[i] = True

    def _restored(self, idx: np.ndarray, snapshot: RobotSnapshot) -> None:
        self._fresh[idx] = True

    def _refresh(self, idx: np.ndarray) -> np.ndarray:
        """A new full observation array with the rows `idx` observed afresh, after `_sync`."""
        if len(idx):
            self._sync(idx)
            self._fresh[idx] = False
        return super()._refresh(idx)

    def step(self, actions: np.ndarray) -> EnvStep:
        a = checked_actions(actions, NUM_ACTIONS, self._started)
        distance = np.where(a == FORWARD, STEP, 0.0) - np.where(a == BACKWARD, STEP, 0.0)
        direction = np.stack([np.cos(self._heading), np.sin(self._heading)], axis=1)
        new = self._pos + distance[:, None] * direction
        moving = distance != 0
        moved = moving & ~self._collides(new, moving)
        self._pos = np.where(moved[:, None], new, self._pos)
        self._heading = (self._heading + TURN * ((a == LEFT).astype(float) - (a == RIGHT))) % TWO_PI
        event = self._interact(a)
        self._sync(self._all)
        return self._stepped(event)

    def _interact(self, a: np.ndarray) -> np.ndarray:
        """Break and craft on the object faced (the rules of the grid world); the event of every sub-env."""
        event = np.full(self.num_envs, -1, dtype=np.int16)
        acting = (a == BREAK) | (a == CRAFT)
        if not len(self._codes) or not acting.any():
            return event
        d = self._centres - self._pos[:, None, :]
        off = (np.arctan2(d[..., 1], d[..., 0]) - self._heading[:, None] + math.pi) % TWO_PI - math.pi
        near = self._in_reach(acting) & (np.abs(off) <= FACING)
        target = np.where(near, np.linalg.norm(d, axis=2), np.inf).argmin(axis=1)
        facing = near.any(axis=1)
        code = self._codes[target]
        broken = self._rules.act(code, (a == BREAK) & facing, (a == CRAFT) & facing, self._inventory, event)
        self._present[broken, target[broken]] = False
        return event

    def _observe(self, idx: np.ndarray) -> np.ndarray:
        angles = self._heading[idx, None] + BEAM_OFFSETS[None, :]
        dist, which = self._cast(idx, angles)
        code = np.full(which.shape, self._rules.wall, dtype=np.int64)
        if len(self._codes):
            code = np.where(which >= 0, self._codes[np.maximum(which, 0)], code)
        if self.layout.beam_encoding == "paper":
            value = dist / math.hypot(self.spec.width, self.spec.height)
        else:
            value = STEP / (np.maximum(dist - ROBOT_RADIUS, 0.0) + STEP)
        return self.layout.observation(code, value, self._inventory[idx])

    # Read access to the true state, for tests and planners.
    def objects(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Sub-env i: the layout code (1-based class index) and the centre of every object still present."""
        return self._codes[self._present[i]].copy(), self._centres[i][self._present[i]].copy()

    def state(self, i: int) -> tuple[np.ndarray, tuple[float, float, float], tuple[int, ...]]:
        """Sub-env i: centres of the objects still present, pose (x, y, heading), inventory."""
        pose = (float(self._pos[i, 0]), float(self._pos[i, 1]), float(self._heading[i]))
        return self._centres[i][self._present[i]].copy(), pose, tuple(self._inventory[i].tolist())


TARGET_CLASSES = (  # examples/turtlebot.agcl
    PlanClass("world_size", False, ("width", "height")),
    PlanClass("trees", False, ("env", "inv")),
    PlanClass("rocks", False, ("env", "inv")),
    PlanClass("crafting_table", False, ("env",)),
)
TARGET_CONFIG = {  # the paper's target task: a 4 m × 4 m world with 4 trees, 2 rocks and a crafting table
    "world_size.width": 4.0,
    "world_size.height": 4.0,
    "trees.env": 4.0,
    "rocks.env": 2.0,
    "crafting_table.env": 1.0,
    "trees.inv": 0.0,
    "rocks.inv": 0.0,
}


class CraftingRobotEnv(OneEnv):
    """One world of `vec_class` with the gymnasium API; no arguments give the paper's target task."""

    vec_class: type[CraftingRobotVecEnv] = CraftingRobotVecEnv

    def __init__(
        self,
        layout: CraftingLayout | None = None,
        config: Mapping[str, float] | None = None,
        max_steps: int | None = None,  # None: the vec class's default (the catalogue's)
        step_reward: float | None = None,  # None: the vec class's default (the catalogue's)
        seed: int | None = None,
        stream: int = 0,
    ):
        layout = layout if layout is not None else CraftingLayout.from_classes(TARGET_CLASSES)
        config = config if config is not None else TARGET_CONFIG
        vec = self.vec_class(
            layout, config, 1, self.entropy(seed), max_steps, step_reward, first_stream=stream
        )
        beams = np.ones(NUM_BEAMS * layout.beam_width, dtype=np.float32)
        inventory = np.asarray(vec.spec.inventory, dtype=np.float32) + len(vec.spec.codes) + 1
        super().__init__(vec, gym.spaces.Box(0.0, np.concatenate([beams, inventory]), dtype=np.float32))
