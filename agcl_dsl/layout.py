"""What a crafting world is made of: a plan's object classes and sensor layout, one task's world spec, and
which tasks the grid can build.

`CraftingLayout` is fixed for a whole plan (every task of a curriculum shares it, so Q-networks transfer); a
`WorldSpec` is one task's OOMDP initial state turned into integers (size, object counts, initial inventory).

Classes, from the plan: `world_size` (params `width`, `height`) gives the grid size, border walls included.
Every other class with an `env` parameter is an object type placed in the world, in plan order; those that
also have an `inv` parameter are collectable (the `break` action moves them to the inventory, event
"collect <class>") and have an inventory sensor. Distractor classes are placed and sensed like any other.

Settings (the plan's environment block):
- `recipe.<class> = n`: the craft recipe; if any is given the recipe is exactly those entries (n = 0 drops a
  class). Default: `recipe.trees = 2`, `recipe.rocks = 1`.
- `craft_station = "<class>"`: the object the agent must face to craft. Default `crafting_table`; when the
  layout has no such class and none was named, crafting never succeeds.
- `beam_encoding = "inverse" | "paper"`: what a beam reads at distance d: 1 / d (default) or d / the grid's
  diagonal, as the paper's code did (see docs/environments.md for why the default differs).

Pure data and geometry, below both the compiler and the runtime: the runtime's crafting worlds (grid and
Turtlebot) are built from these, and `agclc compile` asks `GRID` (the catalogue's buildability rule of
`agcl/Crafting-v0`) whether a task can be built, with the same `WorldSpec.from_config`, without importing the
runtime or gymnasium.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np

from agcl_dsl.environments import Buildability, EnvironmentConfigError
from agcl_dsl.plan import PlanClass

SIZE_CLASS = "world_size"
SIZE_PARAMS = ("width", "height")
MAX_WORLD_SIDE = 1_024  # cells; a 1e5-wide world would need ~150 GiB across the sub-envs
NUM_BEAMS = 8
DEFAULT_STATION = "crafting_table"
DEFAULT_RECIPE: tuple[tuple[str, int], ...] = (("trees", 2), ("rocks", 1))
RECIPE_PREFIX = "recipe."
STATION_SETTING = "craft_station"
ENCODING_SETTING = "beam_encoding"
BEAM_ENCODINGS = ("inverse", "paper")


@dataclass(frozen=True, slots=True)
class CraftingLayout:
    """Object types (observation slot order), inventory sensors and craft rule shared by a plan's tasks."""

    object_classes: tuple[str, ...]
    inventory_classes: tuple[str, ...]
    recipe: tuple[tuple[str, int], ...] = DEFAULT_RECIPE
    station: str | None = DEFAULT_STATION
    beam_encoding: str = "inverse"

    def __post_init__(self) -> None:
        if len(set(self.object_classes)) != len(self.object_classes):
            raise EnvironmentConfigError(f"duplicate object classes in {self.object_classes}")
        if self.station is not None and self.station not in self.object_classes:
            raise EnvironmentConfigError(
                f"craft station {self.station!r} is not an object class of the world "
                f"(object classes: {', '.join(self.object_classes) or 'none'})"
            )
        if self.station is not None:
            missing = [c for c, _ in self.recipe if c not in self.inventory_classes]
            if missing:
                raise EnvironmentConfigError(
                    f"craft recipe needs {', '.join(missing)} in the inventory, but no class with an `inv` "
                    f"parameter has that name; set the recipe with `recipe.<class> = n` settings"
                )
        if self.beam_encoding not in BEAM_ENCODINGS:
            raise EnvironmentConfigError(
                f"{ENCODING_SETTING} must be one of {', '.join(map(repr, BEAM_ENCODINGS))}, "
                f"got {self.beam_encoding!r}"
            )
        if any(n < 0 for _, n in self.recipe):
            raise EnvironmentConfigError(f"recipe counts must be >= 0, got {dict(self.recipe)}")

    @staticmethod
    def from_classes(
        classes: tuple[PlanClass, ...], settings: Mapping[str, Any] | None = None
    ) -> CraftingLayout:
        settings = settings or {}
        objects = tuple(c.name for c in classes if c.name != SIZE_CLASS and "env" in c.params)
        inventory = tuple(c.name for c in classes if c.name != SIZE_CLASS and "inv" in c.params)
        if SIZE_CLASS not in {c.name for c in classes}:
            raise EnvironmentConfigError(
                f"the crafting world needs a class {SIZE_CLASS!r} with parameters width and height"
            )
        recipe_items = {
            k[len(RECIPE_PREFIX) :]: v for k, v in settings.items() if k.startswith(RECIPE_PREFIX)
        }
        recipe = (
            tuple((name, _recipe_count(name, v)) for name, v in sorted(recipe_items.items()))
            if recipe_items
            else DEFAULT_RECIPE
        )
        recipe = tuple((name, n) for name, n in recipe if n > 0)
        if STATION_SETTING in settings:
            station: str | None = str(settings[STATION_SETTING])
        else:
            station = DEFAULT_STATION if DEFAULT_STATION in objects else None
        encoding = str(settings.get(ENCODING_SETTING, "inverse"))
        return CraftingLayout(objects, inventory, recipe, station, encoding)

    @property
    def collectable(self) -> tuple[str, ...]:
        """Object classes the agent can break into its inventory, in layout order."""
        return tuple(c for c in self.object_classes if c in self.inventory_classes)

    @property
    def event_names(self) -> tuple[str, ...]:
        return tuple(f"collect {c}" for c in self.collectable) + ("craft",)

    @property
    def beam_width(self) -> int:
        """Slots per beam: one per object class, then the wall."""
        return len(self.object_classes) + 1

    @property
    def observation_size(self) -> int:
        return NUM_BEAMS * self.beam_width + len(self.inventory_classes)

    def observation(self, code: np.ndarray, value: np.ndarray, inventory: np.ndarray) -> np.ndarray:
        """Observation rows from what the beams hit (`code` (n, 8), 1-based class codes, the wall last) and
        their values, then the inventory counts (n, inventory classes): the grid's and the Turtlebot's."""
        width = self.beam_width
        obs = np.zeros((len(code), self.observation_size), dtype=np.float32)
        rows = np.arange(len(code))[:, None]
        obs[rows, np.arange(NUM_BEAMS)[None, :] * width + code - 1] = value
        obs[:, NUM_BEAMS * width :] = inventory
        return obs

    def observation_labels(self) -> tuple[str, ...]:
        """A name for every observation slot, in order (`beam<k>.<class>`, `beam<k>.wall`, `inv.<class>`)."""
        slots = (*self.object_classes, "wall")
        beams = tuple(f"beam{k}.{s}" for k in range(NUM_BEAMS) for s in slots)
        return beams + tuple(f"inv.{c}" for c in self.inventory_classes)


@dataclass(frozen=True, slots=True)
class WorldSpec:
    """One task's initial OOMDP state as integers: grid size (walls included), counts, inventory."""

    width: int
    height: int
    counts: tuple[int, ...]  # per layout.object_classes
    inventory: tuple[int, ...]  # per layout.inventory_classes

    @staticmethod
    def from_config(layout: CraftingLayout, config: Mapping[str, float]) -> WorldSpec:
        """Read `world_size.width`, `<class>.env`, `<class>.inv` (missing counts are 0).

        Values are rounded to the nearest integer (noisy descriptions give reals) and counts clipped at 0.
        """
        size = []
        for param in ("width", "height"):
            key = f"{SIZE_CLASS}.{param}"
            if key not in config:
                raise EnvironmentConfigError(f"the task's initial state has no {key!r}")
            size.append(whole_count(key, config[key]))
        width, height = size
        if width < 3 or height < 3:
            raise EnvironmentConfigError(
                f"world {width}x{height} is too small: width and height must be >= 3"
            )
        if width > MAX_WORLD_SIDE or height > MAX_WORLD_SIDE:
            raise EnvironmentConfigError(
                f"world {width}x{height} is too large: width and height must be <= {MAX_WORLD_SIDE}"
            )
        counts = tuple(whole_count(f"{c}.env", config.get(f"{c}.env", 0)) for c in layout.object_classes)
        inventory = tuple(
            whole_count(f"{c}.inv", config.get(f"{c}.inv", 0)) for c in layout.inventory_classes
        )
        free = (width - 2) * (height - 2)
        if sum(counts) > free - 1:
            raise EnvironmentConfigError(
                f"{sum(counts)} objects do not fit a {width}x{height} world ({free} free cells, one is the "
                f"agent's); use a larger world_size or fewer objects"
            )
        return WorldSpec(width, height, counts, inventory)


def _recipe_count(name: str, value: Any) -> int:
    whole = isinstance(value, int | float) and math.isfinite(value) and value >= 0 and value == int(value)
    if isinstance(value, bool) or not whole:
        raise EnvironmentConfigError(f"{RECIPE_PREFIX}{name} must be a whole number >= 0, got {value!r}")
    return int(value)


def whole_count(key: str, value: Any) -> int:
    """A config value as a count: rounded to the nearest integer (so a noisy -0.3 is 0); a negative count
    is an error."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise EnvironmentConfigError(f"{key} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise EnvironmentConfigError(f"{key} must be finite, got {value!r}")
    count = int(math.floor(v + 0.5))
    if count < 0:
        raise EnvironmentConfigError(f"{key} is a count: it cannot be negative, got {value!r}")
    return count


_PROBE_LIMIT = 1_000  # the largest side tried when asking for the smallest world


@cache
def least_side() -> int:
    """The smallest world side the grid builds (an empty square world), asked of `WorldSpec.from_config`, the
    one place stating it, by building empty worlds of growing side."""
    empty = CraftingLayout((), (), (), None)
    for side in range(_PROBE_LIMIT):
        try:
            WorldSpec.from_config(empty, {f"{SIZE_CLASS}.{p}": side for p in SIZE_PARAMS})
        except EnvironmentConfigError:
            continue
        return side
    raise RuntimeError(f"the crafting grid builds no world up to side {_PROBE_LIMIT}")


def _floors(classes: tuple[PlanClass, ...]) -> dict[str, float]:
    """`world_size.width` / `height` (where the classes have them) are at least `least_side()`."""
    return {f"{c.name}.{p}": float(least_side()) for c in classes if c.name == SIZE_CLASS for p in c.params}


def _unrealisable(
    classes: tuple[PlanClass, ...], settings: Mapping[str, Any], config: Mapping[str, float]
) -> str | None:
    try:
        layout = CraftingLayout.from_classes(classes, settings)
    except EnvironmentConfigError:
        return None  # no task's fault: `agcl run` reports it
    try:
        WorldSpec.from_config(layout, config)
    except EnvironmentConfigError as e:
        return str(e)
    return None


GRID = Buildability(_floors, _unrealisable)  # the crafting grid's rule (`agcl/Crafting-v0` in the catalogue)
