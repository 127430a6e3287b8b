"""The continuous crafting world of the paper's Crafter-Turtlebot task, vectorised, and its gymnasium form.

A kinematic model (no physics engine): the robot moves by fixed steps as in the paper (forward/backward
0.1 m, rotate π/8); a move that would overlap a wall or an object is not made. Objects are discs at
continuous positions (`runtime.envs.continuous`). The classes, observation layout, events, recipe and
settings are those of the grid world (`CraftingLayout`, `Rules`), so plans, the DFA product and the learners
are shared; only the geometry differs.

Actions (6): forward, backward, left, right, break, craft. Break and craft act on the nearest object whose
surface is within `REACH` of the robot's and whose direction is within `FACING` of the heading: break
collects it when its class is collectable ("collect <class>"), craft needs the craft station and the recipe
("craft"). Beams: 8 rays at π/4 steps clockwise from the heading; the slot of the first thing hit holds
STEP / (gap + STEP), gap = the free distance in metres between the robot's surface and the hit (1.0 when
touching, 0.5 one step away); `beam_encoding = "paper"` gives distance / diagonal instead.

`TurtlebotEnv` is one sub-env of a `TurtlebotVecEnv` behind the gymnasium API, so both share one
implementation; `TurtlebotEnv(..., seed=s, stream=i)` reproduces sub-env i of `TurtlebotVecEnv(..., seed=s)`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from runtime.envs.batch import checked_actions, checked_mask, checked_num_envs
from runtime.envs.continuous import (
    FACING,
    OBJECT_RADIUS,
    REACH,
    ROBOT_RADIUS,
    STEP,
    TURN,
    Scene,
    SceneSpec,
    ray_hits,
    sample_scene,
)
from runtime.envs.layout import NUM_BEAMS, CraftingLayout
from runtime.envs.vector import EnvStep
from runtime.envs.world import Rules, episode_rng

FORWARD, BACKWARD, LEFT, RIGHT, BREAK, CRAFT = range(6)
NUM_ACTIONS = 6
BEAM_OFFSETS = -np.arange(NUM_BEAMS) * (math.pi / 4)  # clockwise from the heading
TWO_PI = 2 * math.pi


class TurtlebotVecEnv:
    num_actions = NUM_ACTIONS

    def __init__(
        self,
        layout: CraftingLayout,
        config: Mapping[str, float],
        num_envs: int,
        seed: int,
        max_steps: int = 300,
        step_reward: float = -1.0,
        first_stream: int = 0,
    ):
        self.num_envs = checked_num_envs(num_envs)
        self.layout = layout
        self.spec = SceneSpec.from_config(layout, config)
        self.max_steps = int(max_steps)
        self.step_reward = float(step_reward)
        self.event_names = layout.event_names
        self.observation_size = layout.observation_size
        self.first_stream = int(first_stream)
        self._rules = Rules.from_layout(layout)
        self.reseed(seed)
        n, k = self.num_envs, len(self.spec.codes)
        self._codes = np.array(self.spec.codes, dtype=np.int64)
        self._collectable = self._rules.collect_event[self._codes] >= 0
        self._centres = np.zeros((n, k, 2))
        self._present = np.zeros((n, k), dtype=bool)
        self._pos = np.zeros((n, 2))
        self._heading = np.zeros(n)
        self._inventory = np.zeros((n, len(layout.inventory_classes)), dtype=np.int32)
        self._t = np.zeros(n, dtype=np.int64)
        self._started = np.zeros(n, dtype=bool)
        self._all = np.arange(n)
        self._obs = np.zeros((n, self.observation_size), dtype=np.float32)
        self._reward = np.full(n, self.step_reward, dtype=np.float32)

    def reseed(self, seed: int) -> None:
        """Restart every sub-env's generator: sub-env i draws from stream first_stream + i of `seed`."""
        self._rngs = [episode_rng(seed, self.first_stream + i) for i in range(self.num_envs)]

    def load_scene(self, i: int, scene: Scene) -> np.ndarray:
        """Put sub-env i in `scene` (a reset to a given state; `reset_where` samples one); the full obs."""
        if scene.positions.shape != self._centres.shape[1:]:
            raise ValueError(f"scene has {len(scene.positions)} objects, the task {len(self.spec.codes)}")
        self._put(i, scene)
        return self._refresh(np.array([i]))

    def reset(self) -> np.ndarray:
        return self.reset_where(np.ones(self.num_envs, dtype=bool))

    def reset_where(self, mask: np.ndarray) -> np.ndarray:
        idx = checked_mask(mask, self.num_envs)
        for i in idx.tolist():
            self._put(i, sample_scene(self._rngs[i], self.spec))
        return self._refresh(idx)

    def _put(self, i: int, scene: Scene) -> None:
        self._centres[i] = scene.positions
        self._present[i] = True
        self._pos[i] = scene.x, scene.y
        self._heading[i] = scene.heading % TWO_PI
        self._inventory[i] = scene.inventory
        self._t[i] = 0
        self._started[i] = True

    def _refresh(self, idx: np.ndarray) -> np.ndarray:
        """A new full observation array with the rows `idx` observed afresh."""
        obs = self._obs.copy()
        if len(idx):
            obs[idx] = self._observe(idx)
        self._obs = obs
        return obs

    def step(self, actions: np.ndarray) -> EnvStep:
        a = checked_actions(actions, NUM_ACTIONS, self._started)
        rules = self._rules
        self._move(np.where(a == FORWARD, STEP, 0.0) - np.where(a == BACKWARD, STEP, 0.0))
        self._heading = (self._heading + TURN * ((a == LEFT).astype(float) - (a == RIGHT))) % TWO_PI
        event = np.full(self.num_envs, -1, dtype=np.int16)
        target, facing = self._facing()
        code = self._codes[target] if len(self._codes) else np.zeros(self.num_envs, dtype=np.int64)
        broken = np.flatnonzero((a == BREAK) & facing & (rules.collect_event[code] >= 0))
        if len(broken):
            self._present[broken, target[broken]] = False
            self._inventory[broken, rules.inventory_slot[code[broken]]] += 1
            event[broken] = rules.collect_event[code[broken]]
        if rules.station_code >= 0:
            ready = (self._inventory >= rules.recipe).all(axis=1)
            crafted = np.flatnonzero((a == CRAFT) & facing & (code == rules.station_code) & ready)
            if len(crafted):
                self._inventory[crafted] -= rules.recipe
                event[crafted] = rules.craft_event
        self._t += 1
        self._obs = self._observe(self._all)
        return EnvStep(self._obs, self._reward.copy(), self._t >= self.max_steps, event)

    def _move(self, distance: np.ndarray) -> None:
        direction = np.stack([np.cos(self._heading), np.sin(self._heading)], axis=1)
        new = self._pos + distance[:, None] * direction
        inside = (
            (new[:, 0] >= ROBOT_RADIUS)
            & (new[:, 0] <= self.spec.width - ROBOT_RADIUS)
            & (new[:, 1] >= ROBOT_RADIUS)
            & (new[:, 1] <= self.spec.height - ROBOT_RADIUS)
        )
        gaps = np.linalg.norm(self._centres - new[:, None, :], axis=2)
        collides = (self._present & (gaps < ROBOT_RADIUS + OBJECT_RADIUS)).any(axis=1)
        moved = (distance != 0) & inside & ~collides
        self._pos = np.where(moved[:, None], new, self._pos)

    def _facing(self) -> tuple[np.ndarray, np.ndarray]:
        """Per env: the index of the nearest object within reach and in front, and whether there is one."""
        if not len(self._codes):
            return np.zeros(self.num_envs, dtype=np.int64), np.zeros(self.num_envs, dtype=bool)
        d = self._centres - self._pos[:, None, :]
        dist = np.linalg.norm(d, axis=2)
        off = (np.arctan2(d[..., 1], d[..., 0]) - self._heading[:, None] + math.pi) % TWO_PI - math.pi
        near = self._present & (dist - ROBOT_RADIUS - OBJECT_RADIUS <= REACH) & (np.abs(off) <= FACING)
        target = np.where(near, dist, np.inf).argmin(axis=1)
        return target, near.any(axis=1)

    def _observe(self, idx: np.ndarray) -> np.ndarray:
        angles = self._heading[idx, None] + BEAM_OFFSETS[None, :]
        dist, which = ray_hits(
            self._pos[idx], angles, self._centres[idx], self._present[idx], self.spec.width, self.spec.height
        )
        code = np.full(which.shape, self._rules.wall, dtype=np.int64)
        if len(self._codes):
            code = np.where(which >= 0, self._codes[np.maximum(which, 0)], code)
        if self.layout.beam_encoding == "paper":
            value = dist / math.hypot(self.spec.width, self.spec.height)
        else:
            value = STEP / (np.maximum(dist - ROBOT_RADIUS, 0.0) + STEP)
        width = self.layout.beam_width
        obs = np.zeros((len(idx), self.observation_size), dtype=np.float32)
        rows = np.arange(len(idx))[:, None]
        obs[rows, np.arange(NUM_BEAMS)[None, :] * width + code - 1] = value
        obs[:, NUM_BEAMS * width :] = self._inventory[idx]
        return obs

    # Read access to the true state, for tests and planners.
    def state(self, i: int) -> tuple[np.ndarray, tuple[float, float, float], tuple[int, ...]]:
        """Sub-env i: centres of the objects still present, pose (x, y, heading), inventory."""
        pose = (float(self._pos[i, 0]), float(self._pos[i, 1]), float(self._heading[i]))
        return self._centres[i][self._present[i]].copy(), pose, tuple(self._inventory[i].tolist())


class TurtlebotEnv(gym.Env[np.ndarray, np.int64]):
    """One Turtlebot world with the gymnasium API (registered as "agcl/Turtlebot-v0")."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        layout: CraftingLayout,
        config: Mapping[str, float],
        max_steps: int = 300,
        step_reward: float = -1.0,
        seed: int | None = None,
        stream: int = 0,
    ):
        entropy = seed if seed is not None else int(np.random.SeedSequence().entropy % (2**63))
        self._vec = TurtlebotVecEnv(layout, config, 1, entropy, max_steps, step_reward, first_stream=stream)
        self.event_names = layout.event_names
        self.action_space = gym.spaces.Discrete(NUM_ACTIONS)
        spec = self._vec.spec
        beams = np.ones(NUM_BEAMS * layout.beam_width, dtype=np.float32)
        inventory = np.asarray(spec.inventory, dtype=np.float32) + len(spec.codes) + 1
        self.observation_space = gym.spaces.Box(0.0, np.concatenate([beams, inventory]), dtype=np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self._vec.reseed(seed)
        scene = (options or {}).get("scene")
        obs = self._vec.reset() if scene is None else self._vec.load_scene(0, scene)
        return obs[0].copy(), {"event": None}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        out = self._vec.step(np.array([int(action)]))
        event = self.event_names[out.event[0]] if out.event[0] >= 0 else None
        return out.obs[0].copy(), float(out.reward[0]), False, bool(out.truncated[0]), {"event": event}

    def state(self) -> tuple[np.ndarray, tuple[float, float, float], tuple[int, ...]]:
        return self._vec.state(0)
