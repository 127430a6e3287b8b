"""What a task parameter can physically be, and whether the environment can build a task: the only bounds a
noisy OOMDP description is held to.

The paper's noisy description widens or shrinks each declared range [a, b] to [a − N(0, σ), b + N(0, σ)];
nothing in it keeps the result inside [a, b], so the compiler keeps it inside what a parameter can be:
- a parameter declared with a non-negative range is a count or a size and stays ≥ 0 (an assumption stated
  here: `.agcl` has no unit system that says so);
- on `agcl/Crafting-v0`, `world_size.width` / `height` stay ≥ the smallest side the environment accepts. That
  minimum is asked of the environment (`runtime.envs.layout.WorldSpec.from_config`, the one place stating
  it), by building empty worlds of growing side, never restated here.
A task within those bounds can still be one the environment cannot build (more objects than a small world
has free cells): `unrealisable` asks the environment, task by task, with the same `WorldSpec.from_config`
the runtime calls. Other environments state no such rule; there every task within the bounds is realisable.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import cache

from agcl_dsl.model import Model

CRAFTING_ID = "agcl/Crafting-v0"
CUT_LIMIT = 60  # chosen tasks it cannot build excluded before `solver.compile` gives up (E103; --cut-limit)
SIZE_CLASS = "world_size"
_PROBE_LIMIT = 1_000  # the largest side tried when asking for the smallest world


def _layout(model: Model):
    from agcl_dsl.plan import PlanClass
    from runtime.envs.layout import CraftingLayout

    classes = tuple(PlanClass(c.name, c.distractor, tuple(p.name for p in c.params)) for c in model.classes)
    return CraftingLayout.from_classes(classes, model.environment.settings_dict())


@cache
def crafting_min_side() -> int:
    """The smallest world side `agcl/Crafting-v0` builds (an empty square world), asked of its own check."""
    from runtime.envs.errors import EnvironmentConfigError
    from runtime.envs.layout import CraftingLayout, WorldSpec

    empty = CraftingLayout((), (), (), None)
    for side in range(_PROBE_LIMIT):
        config = {f"{SIZE_CLASS}.width": side, f"{SIZE_CLASS}.height": side}
        try:
            WorldSpec.from_config(empty, config)
        except EnvironmentConfigError:
            continue
        return side
    raise RuntimeError(f"agcl/Crafting-v0 builds no world up to side {_PROBE_LIMIT}")


def physical_bounds(model: Model) -> dict[str, tuple[float, float]]:
    """Per parameter, the bounds a (noisy) range is clipped to; ±inf where nothing bounds it."""
    out: dict[str, tuple[float, float]] = {}
    crafting = model.environment.id == CRAFTING_ID
    for ref, p, c in model.params():
        lo = 0.0 if p.lo >= 0 else float("-inf")
        if crafting and c.name == SIZE_CLASS:
            lo = max(lo, float(crafting_min_side()))
        out[ref] = (lo, float("inf"))
    return out


def unrealisable(model: Model, config: Mapping[str, float]) -> str | None:
    """Why the environment cannot build the task with this initial state (None when it can). A layout the
    environment refuses whatever the task (no `world_size` class, a bad recipe) is no task's fault: None, and
    `agcl run` reports it."""
    if model.environment.id != CRAFTING_ID:
        return None
    from runtime.envs.errors import EnvironmentConfigError
    from runtime.envs.layout import WorldSpec

    try:
        layout = _layout(model)
    except EnvironmentConfigError:
        return None
    try:
        WorldSpec.from_config(layout, config)
    except EnvironmentConfigError as e:
        return str(e)
    return None
