"""Shared inputs for the crafting env tests: the pogo-stick plan's classes (with a distractor) and configs."""

from __future__ import annotations

import numpy as np

from agcl_dsl.layout import CraftingLayout
from agcl_dsl.plan import PlanClass
from runtime.envs.world import World, wall_code

POGO_CLASSES = (
    PlanClass("world_size", False, ("width", "height")),
    PlanClass("trees", False, ("env", "inv")),
    PlanClass("rocks", False, ("env", "inv")),
    PlanClass("crafting_table", False, ("env",)),
    PlanClass("gems", True, ("env", "inv")),
)
LAYOUT = CraftingLayout.from_classes(POGO_CLASSES)


def world_config(width: int = 12, height: int = 12, **counts: float) -> dict[str, float]:
    """An OOMDP initial state: `trees=4` sets trees.env, `trees_inv=2` sets trees.inv."""
    config = {"world_size.width": float(width), "world_size.height": float(height)}
    for key, value in counts.items():
        ref = f"{key.removesuffix('_inv')}.inv" if key.endswith("_inv") else f"{key}.env"
        config[ref] = float(value)
    return config


TARGET = world_config(12, 12, trees=4, rocks=2, crafting_table=1, gems=2)


def hand_world(
    width: int,
    height: int,
    objects: dict[tuple[int, int], str],
    pose: tuple[int, int, int],
    inventory: tuple[int, ...] = (0, 0, 0),
) -> World:
    """A world of LAYOUT with objects at the given (x, y) cells and the agent at pose (x, y, heading)."""
    grid = np.zeros((height, width), dtype=np.int8)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = wall_code(len(LAYOUT.object_classes))
    for (x, y), name in objects.items():
        grid[y, x] = LAYOUT.object_classes.index(name) + 1
    return World(grid, *pose, inventory)
