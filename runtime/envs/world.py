"""The crafting world's geometry and its random initial state: shared by the single and the vectorised env.

Grid: `grid[y, x]` int8, 0 = empty, k = the k-th object class of the layout (1-based), `wall_code(layout)` on
the border. Headings 0..3 = north (y − 1), east, south, west; `left` turns to heading − 1, `right` to
heading + 1. Beam directions 0..7 run clockwise from north in π/4 steps; the agent's beam k points along
absolute direction (2·heading + k) mod 8, so beam 0 looks forward, beam 2 right, beam 4 back, beam 6 left.

Initial state (`sample_world`, consuming the generator in one fixed way so both envs agree): objects are
placed one after another, scanning the interior cells in one random order, on the first cell that passes the
strictest rule still satisfiable: (0) at least 2 cells from the border and no object in its 4-neighbourhood;
(1) anywhere inside with no object in its 4-neighbourhood; (2) any free interior cell. Small worlds that
cannot fit every object under rule 0 thus still get all of them (an object may then touch a wall or another
object). The agent then takes a uniformly random free interior cell and a uniformly random heading.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from dataclasses import dataclass

import numpy as np

from agcl_dsl.layout import CraftingLayout, WorldSpec
from runtime.envs.snapshot import InventoryGoal

FORWARD, LEFT, RIGHT, BREAK, CRAFT = range(5)
NUM_ACTIONS = 5
ACTION_NAMES = ("forward", "left", "right", "break", "craft")
EMPTY = 0

HEADING_DX = np.array([0, 1, 0, -1], dtype=np.int64)
HEADING_DY = np.array([-1, 0, 1, 0], dtype=np.int64)
BEAM_DX = np.array([0, 1, 1, 1, 0, -1, -1, -1], dtype=np.int64)
BEAM_DY = np.array([-1, -1, 0, 1, 1, 1, 0, -1], dtype=np.int64)
MIN_BORDER_DISTANCE = 2


def beam_values(encoding: str, width: int, height: int) -> np.ndarray:
    """`table[d, s]`: what a beam along direction d reads when its first hit is s cells away (0 for s = 0).

    "inverse": 1 / Euclidean length (√2 per diagonal cell); "paper": Euclidean length / the grid's diagonal.
    """
    steps = np.arange(max(width, height) + 1, dtype=np.float64)
    lengths = np.where(np.arange(8)[:, None] % 2 == 1, math.sqrt(2.0), 1.0) * steps[None, :]
    if encoding == "paper":
        return (lengths / math.hypot(width, height)).astype(np.float32)
    if encoding != "inverse":
        raise ValueError(f"unknown beam encoding {encoding!r}")
    with np.errstate(divide="ignore"):
        return np.where(lengths > 0, 1.0 / lengths, 0.0).astype(np.float32)


def wall_code(num_object_classes: int) -> int:
    return num_object_classes + 1


def episode_rng(seed: int, stream: int) -> np.random.Generator:
    """The generator of sub-env `stream` of a run seeded with `seed`."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence([int(seed), int(stream)])))


@dataclass(frozen=True, slots=True)
class World:
    grid: np.ndarray  # (height, width) int8
    x: int
    y: int
    heading: int
    inventory: tuple[int, ...]


def sample_world(rng: np.random.Generator, spec: WorldSpec) -> World:
    width, height = spec.width, spec.height
    inner_w, inner_h = width - 2, height - 2
    grid = np.zeros((height, width), dtype=np.int8)
    wall = wall_code(len(spec.counts))
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = wall
    objects = [code for code, n in enumerate(spec.counts, start=1) for _ in range(n)]
    order = rng.permutation(inner_w * inner_h).tolist()
    occupied: set[int] = set()  # interior cell indices c = (y - 1) * inner_w + (x - 1)
    placed = 0
    for rule in range(3):
        for c in order:
            if placed == len(objects):
                break
            if c in occupied or not _allowed(rule, c, inner_w, inner_h, occupied):
                continue
            occupied.add(c)
            grid[1 + c // inner_w, 1 + c % inner_w] = objects[placed]
            placed += 1
    u_cell, u_heading = rng.random(2).tolist()
    c = int(u_cell * (inner_w * inner_h - len(occupied)))  # the c-th free cell, counted in index order
    for o in sorted(occupied):
        if o > c:
            break
        c += 1
    return World(grid, 1 + c % inner_w, 1 + c // inner_w, int(u_heading * 4), tuple(spec.inventory))


def _allowed(rule: int, c: int, inner_w: int, inner_h: int, occupied: set[int]) -> bool:
    cy, cx = divmod(c, inner_w)
    if rule == 0:
        margin = MIN_BORDER_DISTANCE - 1  # interior coordinates start 1 cell from the border
        if not (margin <= cx < inner_w - margin and margin <= cy < inner_h - margin):
            return False
    if rule <= 1:
        neighbours = (
            (cx > 0 and c - 1 in occupied)
            or (cx < inner_w - 1 and c + 1 in occupied)
            or (cy > 0 and c - inner_w in occupied)
            or (cy < inner_h - 1 and c + inner_w in occupied)
        )
        if neighbours:
            return False
    return True


@dataclass(frozen=True, slots=True)
class Rules:
    """The layout's dynamics as lookup tables indexed by grid code (length: wall code + 1)."""

    collect_event: np.ndarray  # code → index into event_names of "collect <class>", or -1
    inventory_slot: np.ndarray  # code → inventory sensor index, or -1
    station_code: int  # grid code of the craft station, -1 when crafting is impossible
    recipe: np.ndarray  # (num inventory classes,) int32: what a craft consumes
    craft_event: int
    wall: int

    @staticmethod
    def from_layout(layout: CraftingLayout) -> Rules:
        n = len(layout.object_classes)
        collect = np.full(n + 2, -1, dtype=np.int16)
        slot = np.full(n + 2, -1, dtype=np.int64)
        for e, name in enumerate(layout.collectable):
            code = layout.object_classes.index(name) + 1
            collect[code] = e
            slot[code] = layout.inventory_classes.index(name)
        recipe = np.zeros(len(layout.inventory_classes), dtype=np.int32)
        for name, count in layout.recipe:
            recipe[layout.inventory_classes.index(name)] = count
        station = -1 if layout.station is None else layout.object_classes.index(layout.station) + 1
        return Rules(collect, slot, station, recipe, len(layout.collectable), wall_code(n))

    def act(
        self,
        code: np.ndarray,
        breaking: np.ndarray,
        crafting: np.ndarray,
        inventory: np.ndarray,
        event: np.ndarray,
    ) -> np.ndarray:
        """Break and craft in every sub-env at once (the grid's and the Turtlebot's one rule): `code` is the
        code of the thing each sub-env faces, `breaking` / `crafting` where it breaks / crafts on it. A
        collectable one goes to the inventory ("collect <class>"); crafting at the station with the recipe in
        the inventory consumes it ("craft"). Updates `inventory` and `event` in place; returns the sub-envs
        that collected, whose object the caller removes from its world."""
        broken = np.flatnonzero(breaking & (self.collect_event[code] >= 0))
        if len(broken):
            inventory[broken, self.inventory_slot[code[broken]]] += 1
            event[broken] = self.collect_event[code[broken]]
        if self.station_code >= 0:
            ready = (inventory >= self.recipe).all(axis=1)
            crafted = np.flatnonzero(crafting & (code == self.station_code) & ready)
            if len(crafted):
                inventory[crafted] -= self.recipe
                event[crafted] = self.craft_event
        return broken


class CraftingVec(InventoryGoal):
    """What the vectorised crafting worlds (the grid, both Turtlebots) share on top of `VecEnvBase`: a
    `CraftingLayout`, its event names and break/craft `Rules`, the sub-envs' inventory counts, and the goal
    rule of the inventory counts (`InventoryGoal`). `_allocate` sets these up, then `_allocate_world` the
    world's own arrays."""

    layout: CraftingLayout
    num_envs: int

    def _allocate(self) -> None:
        layout = self.layout
        self.event_names = layout.event_names
        self._rules = Rules.from_layout(layout)
        self._inventory = np.zeros((self.num_envs, len(layout.inventory_classes)), dtype=np.int32)
        self._allocate_world()

    @abstractmethod
    def _allocate_world(self) -> None: ...
