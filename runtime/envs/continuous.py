"""Geometry of the continuous crafting world (the Crafter-Turtlebot task): scene sampling and ray casting.

The world is a `width` × `height` metre rectangle bounded by walls; objects are discs of radius
`OBJECT_RADIUS` at continuous positions, the robot a disc of radius `ROBOT_RADIUS` with a heading θ
(radians, counter-clockwise from +x). Positions are float64 metres; all functions work on arrays over envs.

Scene sampling (`sample_scene`, one fixed use of the generator so every env built from the same stream sees
the same scenes): objects are placed one after another (classes in layout order) by rejection sampling,
keeping `WALL_MARGIN` from the walls and `SEPARATION` between centres (room for the robot to pass); after
`TRIES` failed draws for one object the separation is halved, and so on, so crowded small worlds still get
every object. The robot then takes a uniformly random free position (clear of walls and objects) and a
uniformly random heading.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from agcl_dsl.layout import SIZE_CLASS, CraftingLayout, whole_count
from runtime.envs.errors import EnvironmentConfigError

ROBOT_RADIUS = 0.1
OBJECT_RADIUS = 0.1
STEP = 0.1  # metres per forward/backward action
TURN = math.pi / 8  # radians per rotate action
REACH = 0.1  # the largest gap between robot and object surfaces for break and craft
FACING = math.pi / 8  # the largest angle between the heading and an object's direction for break and craft
WALL_MARGIN = 0.3
SEPARATION = 2 * OBJECT_RADIUS + 2 * ROBOT_RADIUS + 0.1
TRIES = 200
MIN_SIZE = 1.0


@dataclass(frozen=True, slots=True)
class SceneSpec:
    """One task's initial OOMDP state for the continuous world: size in metres, object codes, inventory."""

    width: float
    height: float
    codes: tuple[int, ...]  # the layout code (1-based class index) of each object, in placement order
    inventory: tuple[int, ...]

    @staticmethod
    def from_config(layout: CraftingLayout, config: Mapping[str, float]) -> SceneSpec:
        size = []
        for param in ("width", "height"):
            key = f"{SIZE_CLASS}.{param}"
            if key not in config:
                raise EnvironmentConfigError(f"the task's initial state has no {key!r}")
            value = float(config[key])
            if not math.isfinite(value) or value < MIN_SIZE:
                raise EnvironmentConfigError(f"{key} must be at least {MIN_SIZE} m, got {config[key]!r}")
            size.append(value)
        counts = [whole_count(f"{c}.env", config.get(f"{c}.env", 0)) for c in layout.object_classes]
        codes = tuple(code for code, n in enumerate(counts, start=1) for _ in range(n))
        inventory = tuple(
            whole_count(f"{c}.inv", config.get(f"{c}.inv", 0)) for c in layout.inventory_classes
        )
        area = (size[0] - 2 * ROBOT_RADIUS) * (size[1] - 2 * ROBOT_RADIUS)
        if len(codes) * (2 * OBJECT_RADIUS + 2 * ROBOT_RADIUS) ** 2 > 0.5 * area:
            raise EnvironmentConfigError(
                f"{len(codes)} objects do not fit a {size[0]:g} x {size[1]:g} m world; "
                f"use a larger world_size or fewer objects"
            )
        return SceneSpec(size[0], size[1], codes, inventory)


@dataclass(frozen=True, slots=True)
class Scene:
    positions: np.ndarray  # (K, 2) float64 object centres
    x: float
    y: float
    heading: float
    inventory: tuple[int, ...]


def sample_scene(rng: np.random.Generator, spec: SceneSpec) -> Scene:
    lo = np.array([WALL_MARGIN, WALL_MARGIN])
    hi = np.array([spec.width - WALL_MARGIN, spec.height - WALL_MARGIN])
    hi = np.maximum(hi, lo)  # narrow worlds: objects on the centre line
    placed = place_apart(rng, lo, hi, len(spec.codes), SEPARATION, TRIES)
    positions = np.array(placed, dtype=np.float64).reshape(len(placed), 2)
    robot_lo = np.array([ROBOT_RADIUS, ROBOT_RADIUS])
    robot_hi = np.array([spec.width - ROBOT_RADIUS, spec.height - ROBOT_RADIUS])
    while True:
        draw = rng.random(3)
        point = robot_lo + draw[:2] * (robot_hi - robot_lo)
        if _clear(point[None, :], placed, ROBOT_RADIUS + OBJECT_RADIUS)[0]:
            return Scene(
                positions, float(point[0]), float(point[1]), float(draw[2] * 2 * math.pi), spec.inventory
            )


def place_apart(
    rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray, count: int, separation: float, tries: int
) -> list[np.ndarray]:
    """`count` points of the box [lo, hi], drawn one after another by rejection sampling, each at least
    `separation` from those before it; after `tries` failed draws for one point the separation is halved,
    and so on (down to 0), so a crowded small box still gets every point. The Panda's cubes use it too."""
    placed: list[np.ndarray] = []
    for _ in range(count):
        gap = separation
        while True:
            points = lo + rng.random((tries, len(lo))) * (hi - lo)
            ok = _clear(points, placed, gap)
            if ok.any():
                placed.append(points[int(np.argmax(ok))])
                break
            gap = gap / 2 if gap > 1e-6 else 0.0
    return placed


def _clear(points: np.ndarray, placed: list[np.ndarray], separation: float) -> np.ndarray:
    if not placed:
        return np.ones(len(points), dtype=bool)
    others = np.array(placed)
    gaps = np.linalg.norm(points[:, None, :] - others[None, :, :], axis=2)
    return (gaps >= separation).all(axis=1)


def ray_hits(
    origin: np.ndarray,
    angle: np.ndarray,
    centres: np.ndarray,
    present: np.ndarray,
    width: float,
    height: float,
) -> tuple[np.ndarray, np.ndarray]:
    """First hit of rays from `origin` (n, 2) at `angle` (n, r) against discs and the walls.

    `centres` (n, K, 2), `present` (n, K). Returns (distance (n, r) from the origin, index (n, r) of the disc
    hit, -1 for a wall).
    """
    ux, uy = np.cos(angle), np.sin(angle)  # (n, r)
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(
            ux > 1e-12, (width - origin[:, :1]) / ux, np.where(ux < -1e-12, -origin[:, :1] / ux, np.inf)
        )
        ty = np.where(
            uy > 1e-12, (height - origin[:, 1:]) / uy, np.where(uy < -1e-12, -origin[:, 1:] / uy, np.inf)
        )
    wall = np.minimum(tx, ty)
    if centres.shape[1] == 0:
        return wall, np.full(wall.shape, -1, dtype=np.int64)
    d = centres - origin[:, None, :]  # (n, K, 2)
    along = ux[:, :, None] * d[:, None, :, 0] + uy[:, :, None] * d[:, None, :, 1]  # (n, r, K)
    across2 = (d**2).sum(axis=2)[:, None, :] - along**2
    inside = OBJECT_RADIUS**2 - across2
    hit = present[:, None, :] & (along > 0) & (inside >= 0)
    t = np.where(hit, along - np.sqrt(np.maximum(inside, 0.0)), np.inf)
    nearest = t.argmin(axis=2)
    t_min = np.take_along_axis(t, nearest[:, :, None], axis=2)[:, :, 0]
    disc = t_min < wall
    return np.where(disc, t_min, wall), np.where(disc, nearest, -1)
