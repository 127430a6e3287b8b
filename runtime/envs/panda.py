"""Panda pick-and-place in PyBullet ("agcl/PandaPickPlace-v0"): reach a cube, pick it, place it at the goal.

Built on PyBullet directly with pybullet_data's `franka_panda/panda.urdf` (not panda-gym: its physics steps
run at ~0.5k steps/s and it has no discrete actions or events). One headless physics client per sub-env.

- **Workspace** (the OOMDP `world_size`, in cm, read as metres): a `length` (x) × `width` (y) box on the table
  (the plane z = 0) centred `BOX_X` in front of the robot's base, `height` tall. `objects.count` cubes of
  edge `CUBE` stand on the table at random positions inside the box (rejection sampling, ≥ `SEPARATION`
  between centres, halved when a small box is crowded), the goal is a random table position, and the gripper
  starts at a random point of the box outside every object's reach ball, open.
- **Actions (8, discretised)**: move the gripper ±x, ±y, ±z by `STEP` (3 cm; clipped to the box, the lowest
  gripper height is a cube's centre on the table), close, open. The commanded gripper position is the state;
  the arm follows it: each step the 7 joints are set (`resetJointState`) to one inverse-kinematics solution
  (`calculateInverseKinematics` from the current joints, gripper pointing down), the fingers to the gripper's
  width, and a held cube to the gripper. There is no `stepSimulation`: grasps are kinematic attachments,
  which keeps a step deterministic and ~10× faster than physics; the arm does not collide with the cubes.
- **Events** (at most one per step): `reach` when the gripper enters the reach ball (radius `reach`) of a
  cube it is not holding; `pick` when `close` is pressed with the gripper open, empty and a cube's centre
  within `grasp` of the gripper on every axis (the cube is then held, the fingers close on it; closing
  elsewhere closes the fingers empty, and only `open` reopens them); `place` when `open` releases a held cube
  with its centre within `place` of the goal horizontally and on the table. Released elsewhere, the cube
  drops straight onto the table. The objective F(reach ∧ F(pick ∧ F place)) is then one reach, one pick and
  one place. A step that lets a held cube go on the table reports, in `EnvStep.achieved`, the gripper minus
  the goal (NaN elsewhere): the place goal is movable in hindsight (`hindsight_goal`, `runtime.envs.goals`),
  for the training option `hindsight` (`runtime.hindsight`).
- **Observation** (fixed size for a plan, `4 · max_objects + 11` floats, metres): the gripper's position
  relative to the box's floor centre (3), its width / open width (1), whether it holds a cube (1); per object
  slot (the setting `max_objects`, default 1): the cube's position relative to the gripper (3) and 1 (1),
  the slots holding the `max_objects` cubes nearest the gripper, nearest first (a held cube, at the
  gripper, is first), and zero past the count; the goal relative to the gripper (3); the box size (3). A
  task with more cubes than slots observes its nearest ones, so with `max_objects = 1` the observation is
  the same whatever the count: what the scripted controller reads (the nearest cube, the goal).
- **Settings**: `max_steps` (default 100), `step_reward` (−1), `goal_reward` (the product's), `max_objects`,
  and the goal tolerances in cm, `reach_radius` (default 4: `REACH`), `grasp_tolerance` (2: `GRASP`) and
  `place_tolerance` (4: `PLACE`), each a finite number in (0, `MAX_TOLERANCE_CM`]; `PandaLayout` holds them
  in metres (`reach`, `grasp`, `place`) for every task of a plan.
- **Saved states** (asymmetric self-play): `snapshot()` / `restore_where(mask, snapshot)` save and restore
  every sub-env's state, the arm's joint angles included (the next inverse-kinematics call starts from them),
  so a restored sub-env steps on exactly as from the snapshot's moment. There is no inventory to compare, so
  the env declares its own match rule (`runtime.envs.snapshot`): a state's goal encoding is which cube is
  held (one-hot over the cubes, all zero for none) ⊕ every cube's centre; a state reaches a goal when it holds
  the same cube (or none) and every cube's centre is within `place` of the goal's.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import pybullet as p
import pybullet_data

from agcl_dsl.environments import ENVIRONMENTS, PANDA_ID
from agcl_dsl.layout import SIZE_CLASS, whole_count
from agcl_dsl.plan import PlanClass
from runtime.envs.base import EnvStep, VecEnvBase
from runtime.envs.batch import checked_actions
from runtime.envs.bullet import Client
from runtime.envs.continuous import place_apart
from runtime.envs.errors import EnvironmentConfigError
from runtime.envs.goals import HindsightGoal
from runtime.envs.gym_form import OneEnv
from runtime.envs.snapshot import take_snapshot

OBJECT_CLASS = "objects"
SIZE_PARAMS = ("length", "width", "height")
MIN_SIZE_CM, MAX_SIZE_CM = 5.0, 60.0
BOX_X = 0.45  # x of the box's centre in the robot's base frame (m)
CUBE = 0.04
HALF = CUBE / 2
STEP = 0.03
REACH = 0.04  # default `reach_radius`: the reach ball's radius around a cube's centre
GRASP = 0.02  # default `grasp_tolerance`: the largest offset of a cube's centre from the gripper, per axis
PLACE = 0.04  # default `place_tolerance`: the largest horizontal distance of a placed cube from the goal
TOLERANCES = (("reach_radius", REACH), ("grasp_tolerance", GRASP), ("place_tolerance", PLACE))  # setting, m
MAX_TOLERANCE_CM = 20.0
SEPARATION = 0.06
TRIES = 200
OPEN_WIDTH = 0.08
EVENTS = ("reach", "pick", "place")
REACH_EVENT, PICK_EVENT, PLACE_EVENT = range(3)
MOVES = np.array(
    [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1], [0, 0, 0], [0, 0, 0]], dtype=float
)
CLOSE, OPEN = 6, 7
NUM_ACTIONS = 8
ACTION_NAMES = ("+x", "-x", "+y", "-y", "+z", "-z", "close", "open")
ARM_JOINTS = tuple(range(7))
FINGERS = (9, 10)
GRIP_LINK = 11  # panda_grasptarget
HOME = (0.0, -0.3, 0.0, -2.2, 0.0, 2.0, math.pi / 4)
DOWN = (1.0, 0.0, 0.0, 0.0)  # gripper pointing down (x, y, z, w): a half turn about x
DEFAULT_MAX_OBJECTS = 1  # the nearest cube: the same observation whatever the count
MAX_CUBES = 16  # cubes in one world (each is a body in every sub-env's physics client)
ARM_ITERATIONS = 1  # inverse-kinematics calls per step
IK_ITERATIONS, IK_RESIDUAL = 60, 1e-4  # per call: the grasp frame then lags the command by ~2 mm on average


@dataclass(frozen=True, slots=True)
class PandaLayout:
    """What every task of a plan shares: the number of object slots in the observation and the goal
    tolerances (metres; the settings `reach_radius`, `grasp_tolerance`, `place_tolerance` in cm)."""

    max_objects: int = DEFAULT_MAX_OBJECTS
    reach: float = REACH  # the reach ball's radius around a cube's centre
    grasp: float = GRASP  # the largest offset of a cube's centre from the gripper, per axis, for a grasp
    place: float = PLACE  # the largest horizontal distance of a placed cube from the goal

    @staticmethod
    def from_classes(
        classes: tuple[PlanClass, ...], settings: Mapping[str, Any] | None = None
    ) -> PandaLayout:
        settings = settings or {}
        by_name = {c.name: c for c in classes}
        size = by_name.get(SIZE_CLASS)
        if size is None or any(q not in size.params for q in SIZE_PARAMS):
            raise EnvironmentConfigError(
                f"the Panda world needs a class {SIZE_CLASS!r} with parameters {', '.join(SIZE_PARAMS)}"
            )
        if OBJECT_CLASS not in by_name or "count" not in by_name[OBJECT_CLASS].params:
            raise EnvironmentConfigError(
                f"the Panda world needs a class {OBJECT_CLASS!r} with a parameter count"
            )
        value = settings.get("max_objects", DEFAULT_MAX_OBJECTS)
        if isinstance(value, bool) or not isinstance(value, int | float) or value < 1 or value != int(value):
            raise EnvironmentConfigError(f"max_objects must be a whole number >= 1, got {value!r}")
        reach, grasp, place = (tolerance(settings, key, default) for key, default in TOLERANCES)
        return PandaLayout(int(value), reach, grasp, place)

    @property
    def observation_size(self) -> int:
        return 4 * self.max_objects + 11


def tolerance(settings: Mapping[str, Any], key: str, default: float) -> float:
    """The setting `key` (cm) in metres, `default` (m) when the settings do not say; a number in
    (0, MAX_TOLERANCE_CM] (so NaN and infinities are refused)."""
    if key not in settings:
        return default
    value = settings[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not 0 < value <= MAX_TOLERANCE_CM:
        raise EnvironmentConfigError(
            f"{key} must be a number of cm, above 0 and at most {MAX_TOLERANCE_CM:g}, got {value!r}"
        )
    return value / 100


@dataclass(frozen=True, slots=True)
class PandaSpec:
    """One task's initial OOMDP state: the box size in metres and the number of cubes."""

    size: tuple[float, float, float]
    count: int

    @staticmethod
    def from_config(layout: PandaLayout, config: Mapping[str, float]) -> PandaSpec:
        size = []
        for param in SIZE_PARAMS:
            key = f"{SIZE_CLASS}.{param}"
            if key not in config:
                raise EnvironmentConfigError(f"the task's initial state has no {key!r}")
            value = float(config[key])
            if not (math.isfinite(value) and MIN_SIZE_CM <= value <= MAX_SIZE_CM):
                raise EnvironmentConfigError(
                    f"{key} must be between {MIN_SIZE_CM:g} and {MAX_SIZE_CM:g} cm, got {config[key]!r}"
                )
            size.append(value / 100)
        count = whole_count(f"{OBJECT_CLASS}.count", config.get(f"{OBJECT_CLASS}.count", 0))
        if count > MAX_CUBES:
            raise EnvironmentConfigError(f"{count} objects: the Panda world holds at most {MAX_CUBES} cubes")
        return PandaSpec((size[0], size[1], size[2]), count)

    @property
    def low(self) -> np.ndarray:
        """The gripper's lowest corner (its lowest height is a cube's centre on the table)."""
        return np.array([BOX_X - self.size[0] / 2, -self.size[1] / 2, HALF])

    @property
    def high(self) -> np.ndarray:
        return np.array([BOX_X + self.size[0] / 2, self.size[1] / 2, max(self.size[2], HALF)])


@dataclass(frozen=True, slots=True)
class PandaScene:
    """An initial state: cube centres (count, 3), the goal (3) and the gripper (3), metres, base frame."""

    objects: np.ndarray
    goal: np.ndarray
    gripper: np.ndarray


def sample_scene(rng: np.random.Generator, spec: PandaSpec, reach: float = REACH) -> PandaScene:
    """Cubes and the goal apart on the table, the gripper outside every cube's reach ball (radius `reach`)."""
    inset = np.minimum(HALF, np.array(spec.size[:2]) / 2)  # a cube stays inside the box
    lo, hi = spec.low[:2] + inset, spec.high[:2] - inset
    placed = place_apart(rng, lo, hi, spec.count + 1, SEPARATION, TRIES)  # the cubes, then the goal
    table = np.array([[x, y, HALF] for x, y in placed])
    objects, goal = table[:-1], table[-1]
    points = spec.low + rng.random((TRIES, 3)) * (spec.high - spec.low)
    if len(objects):
        far = (np.linalg.norm(points[:, None, :] - objects[None, :, :], axis=2) > reach).all(axis=1)
        points = points[far] if far.any() else spec.high[None, :]  # a crowded tiny box: the top corner
    return PandaScene(objects.reshape(spec.count, 3), goal, points[0])


@dataclass(frozen=True, slots=True)
class PandaSnapshot:
    """The full state of every sub-env of a `PandaPickPlaceVecEnv` at one moment (copies, never modified)."""

    objects: np.ndarray  # (N, count, 3) cube centres
    goal: np.ndarray  # (N, 3)
    grip: np.ndarray  # (N, 3) the commanded gripper position
    width: np.ndarray  # (N,)
    held: np.ndarray  # (N,) int64, −1: none
    near: np.ndarray  # (N,) bool: a free cube was in reach (the reach event fires on entering)
    t: np.ndarray  # (N,) int64: steps since the sub-env's last reset
    started: np.ndarray  # (N,) bool: whether the sub-env had been reset (a state to restore) at all
    joints: np.ndarray  # (N, 9) the arm's and the fingers' joint angles


class _Cell:
    """One sub-env's physics world: the Panda, the cubes and a goal marker in their own DIRECT client."""

    def __init__(self, count: int):
        self._client = Client()
        self.client = c = self._client.id
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
        self.plane = p.loadURDF("plane.urdf", physicsClientId=c)
        flags = p.URDF_IGNORE_VISUAL_SHAPES  # headless: the meshes would cost ~60 MB a client
        self.robot = p.loadURDF("franka_panda/panda.urdf", useFixedBase=True, flags=flags, physicsClientId=c)
        box = p.createCollisionShape(p.GEOM_BOX, halfExtents=[HALF] * 3, physicsClientId=c)
        self.cubes = [p.createMultiBody(0.1, box, -1, [0, 0, HALF], physicsClientId=c) for _ in range(count)]
        marker = p.createVisualShape(p.GEOM_SPHERE, radius=0.01, rgbaColor=[0, 1, 0, 0.5], physicsClientId=c)
        self.goal = p.createMultiBody(0, -1, marker, [0, 0, HALF], physicsClientId=c)

    def arm(self, gripper: np.ndarray, width: float, home: bool, iterations: int) -> None:
        """Pose the arm toward `gripper` by inverse kinematics (from HOME when `home`); set the fingers."""
        c = self.client
        if home:
            for j, q in zip(ARM_JOINTS, HOME, strict=True):
                p.resetJointState(self.robot, j, q, physicsClientId=c)
        for _ in range(iterations):
            q = p.calculateInverseKinematics(
                self.robot,
                GRIP_LINK,
                gripper.tolist(),
                DOWN,
                maxNumIterations=IK_ITERATIONS,
                residualThreshold=IK_RESIDUAL,
                physicsClientId=c,
            )
            for j in ARM_JOINTS:
                p.resetJointState(self.robot, j, q[j], physicsClientId=c)
        for j in FINGERS:
            p.resetJointState(self.robot, j, width / 2, physicsClientId=c)

    def joints(self) -> np.ndarray:
        states = p.getJointStates(self.robot, ARM_JOINTS + FINGERS, physicsClientId=self.client)
        return np.array([state[0] for state in states])

    def set_joints(self, angles: np.ndarray) -> None:
        for j, q in zip(ARM_JOINTS + FINGERS, angles.tolist(), strict=True):
            p.resetJointState(self.robot, j, q, physicsClientId=self.client)

    def put(self, cube: int, at: np.ndarray) -> None:
        p.resetBasePositionAndOrientation(
            self.cubes[cube], at.tolist(), [0, 0, 0, 1], physicsClientId=self.client
        )

    def mark_goal(self, at: np.ndarray) -> None:
        p.resetBasePositionAndOrientation(self.goal, at.tolist(), [0, 0, 0, 1], physicsClientId=self.client)

    def grip_position(self) -> np.ndarray:
        """Where the arm's grasp frame is (forward kinematics)."""
        state = p.getLinkState(
            self.robot, GRIP_LINK, computeForwardKinematics=True, physicsClientId=self.client
        )
        return np.array(state[4])

    def close(self) -> None:
        self._client.close()


class PandaPickPlaceVecEnv(VecEnvBase[PandaSnapshot]):
    """Many Panda pick-and-place worlds, one physics client each (module docstring)."""

    num_actions = NUM_ACTIONS
    event_names = EVENTS
    catalogue = ENVIRONMENTS[PANDA_ID]
    spec_class = PandaSpec
    snapshot_class = PandaSnapshot
    snapshot_extra = ("joints",)
    layout: PandaLayout
    spec: PandaSpec

    def _allocate(self) -> None:
        n, k = self.num_envs, self.spec.count
        self._objects = np.zeros((n, k, 3))
        self._goal = np.zeros((n, 3))
        self._grip = np.zeros((n, 3))
        self._width = np.full(n, OPEN_WIDTH)
        self._held = np.full(n, -1, dtype=np.int64)
        self._near = np.zeros(n, dtype=bool)
        self._cells = [_Cell(k) for _ in range(n)]

    def _sample(self, rng: np.random.Generator) -> PandaScene:
        return sample_scene(rng, self.spec, self.layout.reach)

    def load_scene(self, i: int, scene: PandaScene) -> np.ndarray:
        """Put sub-env i in `scene`; the full observation."""
        if scene.objects.shape != self._objects.shape[1:]:
            raise ValueError(f"scene has {len(scene.objects)} objects, the task {self.spec.count}")
        self._put(i, scene)
        return self._refresh(np.array([i]))

    def _put(self, i: int, scene: PandaScene) -> None:
        self._objects[i] = scene.objects
        self._goal[i] = scene.goal
        self._grip[i] = np.clip(scene.gripper, self.spec.low, self.spec.high)
        self._width[i] = OPEN_WIDTH
        self._held[i] = -1
        self._near[i] = self._free_in_reach(np.array([i]))[0]
        self._t[i] = 0
        self._started[i] = True
        cell = self._cells[i]
        for k in range(self.spec.count):
            cell.put(k, scene.objects[k])
        cell.mark_goal(scene.goal)
        cell.arm(self._grip[i], OPEN_WIDTH, home=True, iterations=3)

    def snapshot(self) -> PandaSnapshot:
        """A copy of every sub-env's state (the arm's joint angles included), for `restore_where`."""
        return take_snapshot(self, PandaSnapshot, joints=np.stack([cell.joints() for cell in self._cells]))

    def _restored(self, idx: np.ndarray, snapshot: PandaSnapshot) -> None:
        """The restored sub-envs' physics worlds: the arm's joints, the cubes, the goal marker."""
        for i in idx.tolist():
            cell = self._cells[i]
            cell.set_joints(snapshot.joints[i])
            for k in range(self.spec.count):
                cell.put(k, self._objects[i, k])
            cell.mark_goal(self._goal[i])

    @property
    def hindsight_goal(self) -> HindsightGoal:
        """The place goal, movable in hindsight (`runtime.envs.goals`): its observation columns (the goal
        relative to the gripper), the place event and the horizontal place tolerance."""
        start = 5 + 4 * self.layout.max_objects
        return HindsightGoal(start, start + 3, PLACE_EVENT, self.layout.place, 2)

    @property
    def goal_rule(self) -> str:
        """The saved-state match rule in words; its distance is the place tolerance."""
        return f"the cube held and every cube's centre within {self.layout.place * 100:g} cm"

    def goal_of(self, snapshot: PandaSnapshot) -> np.ndarray:
        """Which cube is held (one-hot, zero for none) ⊕ every cube's centre (metres), one row per sub-env."""
        n, k = snapshot.objects.shape[:2]
        held = np.zeros((n, k), dtype=np.float32)
        holding = np.flatnonzero(snapshot.held >= 0)
        held[holding, snapshot.held[holding]] = 1.0
        return np.concatenate([held, snapshot.objects.reshape(n, 3 * k).astype(np.float32)], axis=1)

    def goal_reached(self, state: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """The same cube held (or none) and every cube within the place tolerance of its goal centre."""
        k = self.spec.count
        offset = (state[:, k:] - goal[:, k:]).reshape(len(state), k, 3)
        close = (np.linalg.norm(offset, axis=2) <= self.layout.place + 1e-6).all(axis=1)
        return (state[:, :k] == goal[:, :k]).all(axis=1) & close

    def _free_in_reach(self, idx: np.ndarray) -> np.ndarray:
        if not self.spec.count:
            return np.zeros(len(idx), dtype=bool)
        dist = np.linalg.norm(self._objects[idx] - self._grip[idx, None, :], axis=2)
        free = np.arange(self.spec.count)[None, :] != self._held[idx, None]
        return (free & (dist <= self.layout.reach)).any(axis=1)

    def step(self, actions: np.ndarray) -> EnvStep:
        a = checked_actions(actions, NUM_ACTIONS, self._started)
        n, rows = self.num_envs, np.arange(self.num_envs)
        event = np.full(n, -1, dtype=np.int16)
        achieved = np.full((n, 3), np.nan)
        self._grip = np.clip(self._grip + STEP * MOVES[a], self.spec.low, self.spec.high)
        holding = self._held >= 0
        self._objects[rows[holding], self._held[holding]] = self._grip[holding]
        if self.spec.count:
            offset = np.abs(self._objects - self._grip[:, None, :])
            graspable = (offset <= self.layout.grasp + 1e-9).all(axis=2)
            target = np.where(graspable, offset.sum(axis=2), np.inf).argmin(axis=1)
            picks = (a == CLOSE) & ~holding & (self._width == OPEN_WIDTH) & graspable.any(axis=1)
            self._held[picks] = target[picks]
            event[picks] = PICK_EVENT
            self._width = np.where(picks, CUBE, np.where((a == CLOSE) & ~holding, 0.0, self._width))
            released = (a == OPEN) & holding
            cube = self._held[released]
            horizontal = np.linalg.norm(self._grip[released, :2] - self._goal[released, :2], axis=1)
            on_table = self._grip[released, 2] <= HALF + 1e-9
            event[released] = np.where((horizontal <= self.layout.place) & on_table, PLACE_EVENT, -1)
            down = rows[released][on_table]  # a cube let go on the table: a place, were the goal there
            achieved[down] = self._grip[down] - self._goal[down]
            self._objects[rows[released], cube, 2] = HALF  # a cube let go drops onto the table
            self._held[released] = -1
        self._width = np.where(a == OPEN, OPEN_WIDTH, self._width)
        near = self._free_in_reach(rows)
        event = np.where((event < 0) & near & ~self._near & (a < CLOSE), REACH_EVENT, event).astype(np.int16)
        self._near = near
        for i, cell in enumerate(self._cells):
            cell.arm(self._grip[i], self._width[i], home=False, iterations=ARM_ITERATIONS)
            held = self._held[i]
            if held >= 0 or a[i] == OPEN:
                for k in range(self.spec.count):
                    cell.put(k, self._objects[i, k])
        return self._stepped(event, achieved)

    def _observe(self, idx: np.ndarray) -> np.ndarray:
        m = self.layout.max_objects
        grip = self._grip[idx]
        floor_centre = np.array([BOX_X, 0.0, 0.0])
        slots = np.zeros((len(idx), m, 4))
        offsets = self._objects[idx] - grip[:, None, :]
        order = np.argsort(np.linalg.norm(offsets, axis=2), axis=1, kind="stable")[:, :m]  # the nearest m
        seen = order.shape[1]
        slots[:, :seen, :3] = np.take_along_axis(offsets, order[:, :, None], axis=1)
        slots[:, :seen, 3] = 1.0
        parts = [
            grip - floor_centre,
            (self._width[idx] / OPEN_WIDTH)[:, None],
            (self._held[idx] >= 0).astype(float)[:, None],
            slots.reshape(len(idx), 4 * m),
            self._goal[idx] - grip,
            np.broadcast_to(np.array(self.spec.size), (len(idx), 3)),
        ]
        return np.concatenate(parts, axis=1).astype(np.float32)

    # Read access to the true state, for tests and scripted controllers.
    def state(self, i: int) -> dict[str, Any]:
        """Sub-env i: gripper, width, held cube (−1 none), cube centres, goal."""
        return {
            "gripper": self._grip[i].copy(),
            "width": float(self._width[i]),
            "held": int(self._held[i]),
            "objects": self._objects[i].copy(),
            "goal": self._goal[i].copy(),
        }

    def arm_error(self, i: int) -> float:
        """Distance between the commanded gripper position and where the arm's grasp frame is (metres)."""
        return float(np.linalg.norm(self._cells[i].grip_position() - self._grip[i]))

    def close(self) -> None:
        for cell in self._cells:
            cell.close()


TARGET_CLASSES = (  # examples/panda.agcl
    PlanClass(SIZE_CLASS, False, SIZE_PARAMS),
    PlanClass(OBJECT_CLASS, False, ("count",)),
)
TARGET_CONFIG = {  # the paper's target task: a 50 cm box with 3 objects
    "world_size.length": 50.0,
    "world_size.width": 50.0,
    "world_size.height": 50.0,
    "objects.count": 3.0,
}


class PandaPickPlaceEnv(OneEnv):
    """One Panda world with the gymnasium API (registered as "agcl/PandaPickPlace-v0"); no arguments give
    the paper's target task."""

    def __init__(
        self,
        layout: PandaLayout | None = None,
        config: Mapping[str, float] | None = None,
        max_steps: int | None = None,  # None: the vec class's default (the catalogue's)
        step_reward: float | None = None,  # None: the vec class's default (the catalogue's)
        seed: int | None = None,
        stream: int = 0,
    ):
        layout = layout if layout is not None else PandaLayout()
        config = config if config is not None else TARGET_CONFIG
        vec = PandaPickPlaceVecEnv(
            layout, config, 1, self.entropy(seed), max_steps, step_reward, first_stream=stream
        )
        size = layout.observation_size
        super().__init__(vec, gym.spaces.Box(-1.0, 1.0, shape=(size,), dtype=np.float32))
