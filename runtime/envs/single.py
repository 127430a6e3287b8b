"""`CraftingEnv`: one crafting gridworld as a gymnasium env, written plainly (the vector env's reference).

Actions: Discrete(5) = forward (one cell, if free), left, right (turn π/2), break (the collectable object in
front goes to the inventory: info["event"] = "collect <class>"), craft (facing the craft station with the
recipe in the inventory: the recipe is consumed, info["event"] = "craft"). Reward `step_reward` every step;
the goal reward and the task's termination belong to the env × DFA product, so this env never terminates by
itself and is truncated after `max_steps` steps. Observation: see `runtime.envs.world` for the beams and
`CraftingLayout.observation_labels` for the slot order; a beam holds, in the slot of the class of the first
thing it hits, a value of that distance (`world.beam_values`: 1 / Euclidean distance in cells by default),
0 in its other slots; the inventory sensors hold raw counts.

Seeding: `seed` and `stream` pick the generator `episode_rng(seed, stream)`; sub-env i of a `CraftingVecEnv`
seeded with s is reproduced exactly by `CraftingEnv(..., seed=s, stream=i)`. `reset(seed=s)` restarts it;
`reset(options={"world": World(...)})` starts from a given world instead of a sampled one.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from agcl_dsl.environments import CRAFTING_ID, ENVIRONMENTS
from agcl_dsl.layout import NUM_BEAMS, CraftingLayout, WorldSpec
from runtime.envs.world import (
    BEAM_DX,
    BEAM_DY,
    BREAK,
    CRAFT,
    EMPTY,
    FORWARD,
    HEADING_DX,
    HEADING_DY,
    LEFT,
    NUM_ACTIONS,
    RIGHT,
    Rules,
    World,
    beam_values,
    episode_rng,
    sample_world,
)


class CraftingEnv(gym.Env[np.ndarray, np.int64]):
    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(
        self,
        layout: CraftingLayout,
        config: Mapping[str, float],
        max_steps: int | None = None,  # None: the catalogue's default
        step_reward: float | None = None,  # None: the catalogue's default
        seed: int | None = None,
        stream: int = 0,
        render_mode: str | None = None,
    ):
        self.layout = layout
        self.spec_world = WorldSpec.from_config(layout, config)
        entry = ENVIRONMENTS[CRAFTING_ID]
        self.max_steps = int(entry.max_steps if max_steps is None else max_steps)
        self.step_reward = float(entry.step_reward if step_reward is None else step_reward)
        self.stream = int(stream)
        self.render_mode = render_mode
        self.event_names = layout.event_names
        self._rules = Rules.from_layout(layout)
        self._beam_value = beam_values(
            layout.beam_encoding, self.spec_world.width, self.spec_world.height
        ).tolist()
        self._beam_width = layout.beam_width
        self.action_space = gym.spaces.Discrete(NUM_ACTIONS)
        self.observation_space = gym.spaces.Box(low=0.0, high=self._observation_high(), dtype=np.float32)
        if seed is not None:
            self._np_random = episode_rng(seed, self.stream)
        self._rows: list[list[int]] = []
        self._inventory: list[int] = []
        self._x = self._y = self._heading = self._t = 0

    def _observation_high(self) -> np.ndarray:
        """Beams lie in [0, 1]; an inventory count is at most its start plus one object per interior cell."""
        beams = np.ones(NUM_BEAMS * self._beam_width, dtype=np.float32)
        cells = (self.spec_world.width - 2) * (self.spec_world.height - 2)
        inventory = np.asarray(self.spec_world.inventory, dtype=np.float32) + cells
        return np.concatenate([beams, inventory])

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self._np_random = episode_rng(seed, self.stream)
        world = (options or {}).get("world") or sample_world(self.np_random, self.spec_world)
        self._check_world(world)
        self._rows = world.grid.tolist()
        self._x, self._y, self._heading = world.x, world.y, world.heading
        self._inventory = list(world.inventory)
        self._t = 0
        return self._observe(), {"event": None}

    def _check_world(self, world: World) -> None:
        shape = (self.spec_world.height, self.spec_world.width)
        if world.grid.shape != shape or len(world.inventory) != len(self.layout.inventory_classes):
            raise ValueError(f"world does not fit this env: grid {world.grid.shape}, expected {shape}")
        if world.grid[world.y, world.x] != EMPTY or not 0 <= world.heading < 4:
            raise ValueError("the agent must stand on an empty cell with a heading in 0..3")

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = int(action)
        if not 0 <= a < NUM_ACTIONS:
            raise ValueError(f"action {action!r} is not in 0..{NUM_ACTIONS - 1}")
        if not self._rows:
            raise RuntimeError("reset() the env before stepping it")
        rules, h = self._rules, self._heading
        fx, fy = self._x + int(HEADING_DX[h]), self._y + int(HEADING_DY[h])
        ahead = self._rows[fy][fx]
        event: str | None = None
        if a == FORWARD and ahead == EMPTY:
            self._x, self._y = fx, fy
        elif a == LEFT:
            self._heading = (h - 1) % 4
        elif a == RIGHT:
            self._heading = (h + 1) % 4
        elif a == BREAK and rules.collect_event[ahead] >= 0:
            self._rows[fy][fx] = EMPTY
            self._inventory[int(rules.inventory_slot[ahead])] += 1
            event = self.event_names[int(rules.collect_event[ahead])]
        elif a == CRAFT and ahead == rules.station_code and self._has_recipe():
            for slot, need in enumerate(rules.recipe.tolist()):
                self._inventory[slot] -= need
            event = self.event_names[rules.craft_event]
        self._t += 1
        truncated = self._t >= self.max_steps
        return self._observe(), self.step_reward, False, truncated, {"event": event}

    def _has_recipe(self) -> bool:
        return all(
            have >= need for have, need in zip(self._inventory, self._rules.recipe.tolist(), strict=True)
        )

    def _observe(self) -> np.ndarray:
        obs = np.zeros(self.observation_space.shape, dtype=np.float32)
        rows, width = self._rows, self._beam_width
        for k in range(NUM_BEAMS):
            d = (2 * self._heading + k) % 8
            dx, dy = int(BEAM_DX[d]), int(BEAM_DY[d])
            x, y, s = self._x + dx, self._y + dy, 1
            while rows[y][x] == EMPTY:
                x, y, s = x + dx, y + dy, s + 1
            obs[k * width + rows[y][x] - 1] = self._beam_value[d][s]
        obs[NUM_BEAMS * width :] = self._inventory
        return obs

    # Read access to the true state, for planners in tests and for rendering.
    @property
    def grid(self) -> np.ndarray:
        return np.asarray(self._rows, dtype=np.int8)

    @property
    def pose(self) -> tuple[int, int, int]:
        return self._x, self._y, self._heading

    @property
    def inventory(self) -> tuple[int, ...]:
        return tuple(self._inventory)

    def render(self) -> str | None:
        if self.render_mode != "ansi":
            return None
        glyphs = ".", *(c[0].upper() for c in self.layout.object_classes), "#"
        lines = [[glyphs[v] for v in row] for row in self._rows]
        lines[self._y][self._x] = "^>v<"[self._heading]
        return "\n".join("".join(r) for r in lines)
