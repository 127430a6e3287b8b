"""What a task parameter can physically be, and whether the environment can build a task: the only bounds a
noisy OOMDP description is held to.

The paper's noisy description widens or shrinks each declared range [a, b] to [a − N(0, σ), b + N(0, σ)];
nothing in it keeps the result inside [a, b], so the compiler keeps it inside what a parameter can be:
- a parameter declared with a non-negative range is a count or a size and stays ≥ 0 (an assumption stated
  here: `.agcl` has no unit system that says so);
- a parameter stays ≥ the floor the environment's buildability rule states for it (the catalogue,
  `agcl_dsl.environments`: on `agcl/Crafting-v0`, `world_size.width` / `height` stay ≥ the smallest side the
  grid builds, asked of `agcl_dsl.layout.WorldSpec.from_config`, the one place stating it).
A task within those bounds can still be one the environment cannot build (more objects than a small world
has free cells): `unrealisable` asks the environment's rule, task by task, with the same
`WorldSpec.from_config` the runtime calls. Environments whose catalogue entry states no rule build every task
within the bounds. Nothing here imports the runtime (nor gymnasium).
"""

from __future__ import annotations

from collections.abc import Mapping

from agcl_dsl.environments import build_rule
from agcl_dsl.model import Model
from agcl_dsl.plan import plan_classes

CUT_LIMIT = 60  # chosen tasks it cannot build excluded before `solver.cuts` gives up (E103; --cut-limit)


def has_build_rule(model: Model) -> bool:
    """Whether the model's environment states which tasks it can build (else every task is realisable)."""
    return build_rule(model.environment.id) is not None


def physical_bounds(model: Model) -> dict[str, tuple[float, float]]:
    """Per parameter, the bounds a (noisy) range is clipped to; ±inf where nothing bounds it."""
    rule = build_rule(model.environment.id)
    floors = {} if rule is None else rule.floors(plan_classes(model))
    out: dict[str, tuple[float, float]] = {}
    for ref, p, _ in model.params():
        lo = 0.0 if p.lo >= 0 else float("-inf")
        if ref in floors:
            lo = max(lo, floors[ref])
        out[ref] = (lo, float("inf"))
    return out


def unrealisable(model: Model, config: Mapping[str, float]) -> str | None:
    """Why the environment cannot build the task with this initial state (None when it can). A layout the
    environment refuses whatever the task (no `world_size` class, a bad recipe) is no task's fault: None, and
    `agcl run` reports it."""
    rule = build_rule(model.environment.id)
    if rule is None:
        return None
    return rule.unrealisable(plan_classes(model), model.environment.settings_dict(), config)
