"""Scripted controllers: hand-written policies that complete the robot tasks from the true state.

They read the vectorised env's true state (`objects`, `state`), so they are tools for tests, sanity checks and
the scripted ceiling (`bench/scripted_ceiling.py`: how often a task can be completed within its horizon by a
controller that knows the world), never learners.

- `TurtlebotController`: aim at a target object, drive to it, act (break or craft). Without a DFA it collects
  what the recipe still needs (nearest first), then crafts at the station. `TaskController` steers one per
  sub-env through a task's env × DFA product: at each step the wanted events are those that take the
  sub-env's DFA node one letter closer to the task's goal (`ProductVecEnv.goal_distance`), and the target is
  the nearest present object whose break or craft fires one of them.
- `panda_action`: reach the nearest cube, pick it, carry it over the goal, place it — the order
  F(reach ∧ F(pick ∧ F place)) asks for, so every Panda task's goal (reach, pick or place) lies on its way.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from runtime.envs import panda
from runtime.envs.continuous import FACING, OBJECT_RADIUS, REACH, ROBOT_RADIUS, TURN
from runtime.envs.repeat import RepeatVecEnv
from runtime.envs.robot import BREAK, CRAFT, FORWARD, LEFT, RIGHT, CraftingRobotVecEnv


class TurtlebotController:
    """Drive sub-env `i` to a target object and act on it (module docstring).

    Each step it aims at the target (rotating while the heading is more than half a turn off: π/16, or
    `repeat` · π/16 under action repeat, where one decision turns `repeat` · π/8, at most the π/8 that break
    and craft allow), acts once the target's surface is within reach, and otherwise drives forward; a blocked
    drive (another object in the way) turns it left and drives two steps before aiming again. `wanted` (event
    indices), when set, replaces the recipe's choice of target: the nearest object whose break (collect) or
    craft fires one of them.
    """

    def __init__(self, env: CraftingRobotVecEnv, i: int = 0, repeat: int = 1):
        self.env, self.i = env, i
        self.aim = min(FACING, repeat * TURN / 2)
        rules = env._rules
        self.recipe = rules.recipe
        self.station = rules.station_code
        self.slot = rules.inventory_slot
        self.collect_event = rules.collect_event
        self.craft_event = rules.craft_event
        self.wanted: frozenset[int] | None = None
        self.detour: list[int] = []
        self.last: tuple[float, float] | None = None

    def restart(self) -> None:
        """Forget the episode's detour and last pose (after the sub-env was reset)."""
        self.detour, self.last = [], None

    def target(self) -> tuple[int, np.ndarray] | None:
        codes, centres = self.env.objects(self.i)
        _, (x, y, _), inventory = self.env.state(self.i)
        if self.wanted is None:
            missing = [
                c
                for c in range(1, len(self.slot))
                if self.slot[c] >= 0 and inventory[self.slot[c]] < self.recipe[self.slot[c]]
            ]
            wanted = np.isin(codes, missing) if missing else codes == self.station
            action = np.full(len(codes), BREAK if missing else CRAFT)
        else:
            events = np.array(sorted(self.wanted), dtype=np.int64)
            collects = np.isin(self.collect_event[codes], events) & (self.collect_event[codes] >= 0)
            crafts = (codes == self.station) & bool(np.isin(self.craft_event, events))
            wanted, action = collects | crafts, np.where(collects, BREAK, CRAFT)
        if not wanted.any():
            return None
        dist = np.where(wanted, np.linalg.norm(centres - [x, y], axis=1), np.inf)
        k = int(dist.argmin())
        return int(action[k]), centres[k]

    def act(self) -> int:
        _, (x, y, heading), _ = self.env.state(self.i)
        if self.detour:
            return self.detour.pop(0)
        goal = self.target()
        if goal is None:
            return LEFT
        action, centre = goal
        off = (math.atan2(centre[1] - y, centre[0] - x) - heading + math.pi) % (2 * math.pi) - math.pi
        if abs(off) > self.aim + 1e-9:
            return LEFT if off > 0 else RIGHT
        gap = math.hypot(centre[0] - x, centre[1] - y) - ROBOT_RADIUS - OBJECT_RADIUS
        if gap <= REACH:
            return action
        if self.last == (x, y):  # the last forward was blocked
            self.detour = [FORWARD, FORWARD]
            self.last = None
            return LEFT
        self.last = (x, y)
        return FORWARD


def panda_action(state: dict) -> int:
    """Open if closed empty; move over the nearest cube (x, then y), descend, close; carry it over the goal,
    descend, open.

    It reads none of the goal tolerances (the layout's `reach`, `grasp`, `place`): it closes or opens within
    half a step (`STEP / 2`, 1.5 cm) of its target on each horizontal axis, at the table, which is as close
    as the gripper's 3 cm moves come without first bumping a wall of the box. So it fires reach, pick and
    place under every tolerance at which that end is sure to count (grasp ≥ 1.5 cm, reach and place
    ≥ 1.5 · √2 ≈ 2.1 cm: the defaults and any looser ones); under tighter ones it may miss."""
    g, held = state["gripper"], state["held"]
    if held < 0:
        if state["width"] < panda.OPEN_WIDTH:
            return panda.OPEN
        cubes = state["objects"]
        target = cubes[int(np.argmin(np.linalg.norm(cubes - g, axis=1)))]
    else:
        target = state["goal"]
    d = target - g
    if held >= 0 and g[2] <= panda.HALF + 1e-9 and np.linalg.norm(d[:2]) > panda.STEP:
        return 4  # lift before carrying
    for axis in (0, 1):
        if abs(d[axis]) > panda.STEP / 2:
            return 2 * axis + (0 if d[axis] > 0 else 1)
    if g[2] > panda.HALF + 1e-9:
        return 5
    return panda.CLOSE if held < 0 else panda.OPEN


def wanted_events(table: np.ndarray, goal_distance: np.ndarray, node: int) -> frozenset[int]:
    """The env events (indices) that take DFA node `node` one letter closer to the goal (column 1 + e of
    `table` is event e's successor)."""
    here = int(goal_distance[node])
    nxt = goal_distance[table[node, 1:]]
    return frozenset(np.flatnonzero((nxt >= 0) & (nxt == here - 1)).tolist())


@dataclass
class TaskController:
    """Scripted actions for every sub-env of a product env (`runtime.product.ProductVecEnv`) over a robot
    world: a `TurtlebotController` per sub-env steered by the DFA (module docstring), or `panda_action`."""

    product: object  # ProductVecEnv (or the shaped product): num_envs, env, table, goal_distance, dfa_nodes
    turtlebots: list[TurtlebotController] = field(init=False)

    def __post_init__(self) -> None:
        vec, repeat = base_env(self.product), action_repeat_of(self.product)
        if isinstance(vec, CraftingRobotVecEnv):
            self.turtlebots = [TurtlebotController(vec, i, repeat) for i in range(vec.num_envs)]
        elif isinstance(vec, panda.PandaPickPlaceVecEnv):
            self.turtlebots = []
        else:
            raise TypeError(f"no scripted controller for {type(vec).__name__}")

    def act(self) -> np.ndarray:
        vec = base_env(self.product)
        if not self.turtlebots:
            return np.array([panda_action(vec.state(i)) for i in range(vec.num_envs)], dtype=np.int64)
        nodes = self.product.dfa_nodes  # type: ignore[attr-defined]
        table, distance = self.product.table, self.product.goal_distance  # type: ignore[attr-defined]
        actions = []
        for c, node in zip(self.turtlebots, nodes.tolist(), strict=True):
            c.wanted = wanted_events(table, distance, node)
            actions.append(c.act())
        return np.array(actions, dtype=np.int64)

    def restart(self, done: np.ndarray) -> None:
        """Forget the per-episode memory of the sub-envs whose episode ended."""
        for i in np.flatnonzero(done).tolist():
            if self.turtlebots:
                self.turtlebots[i].restart()


def layers(env: object) -> Iterator[object]:
    """The env and every env under it (its `product`, `env` or `inner` attribute), outermost first."""
    while True:
        yield env
        under = next((getattr(env, a) for a in ("product", "env", "inner") if hasattr(env, a)), None)
        if under is None:
            return
        env = under


def action_repeat_of(env: object) -> int:
    """The action repeat of a product env's world (`runtime.envs.repeat.RepeatVecEnv`; 1 without one)."""
    return next((e.repeat for e in layers(env) if isinstance(e, RepeatVecEnv)), 1)


def base_env(env: object) -> object:
    """The vectorised world under a product env and its wrappers."""
    *_, world = layers(env)
    return world
