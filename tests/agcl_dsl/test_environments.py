"""The environment catalogue states, per id, which of the compiler's models describe it: the buildability
rule (resolved from its entry, not from a compare of ids) and the cost model, the defaults the runtime
and the reward bound read, and the settings `agclc check` accepts (the Panda's goal tolerances)."""

from __future__ import annotations

import pytest

from agcl_dsl.environments import (
    DEFAULT_GOAL_REWARD,
    DEFAULT_STEP_REWARD,
    ENVIRONMENTS,
    PANDA_ID,
    Buildability,
    EnvironmentConfigError,
    build_rule,
    example_path,
    has_cost_model,
)
from agcl_dsl.frontend import check_source
from agcl_dsl.layout import GRID, CraftingLayout, WorldSpec, least_side
from agcl_dsl.plan import PlanClass

POGO = (
    PlanClass("world_size", False, ("width", "height")),
    PlanClass("trees", False, ("env", "inv")),
    PlanClass("crafting_table", False, ("env",)),
)


def test_only_the_grid_has_a_buildability_rule_and_a_cost_model():
    assert {i for i in ENVIRONMENTS if build_rule(i) is not None} == {"agcl/Crafting-v0"}
    assert {i for i in ENVIRONMENTS if has_cost_model(i)} == {"agcl/Crafting-v0"}
    assert build_rule("agcl/Crafting-v0") is GRID
    assert build_rule("agcl/Maze-v9") is None and not has_cost_model("agcl/Maze-v9")


@pytest.mark.parametrize("env_id", sorted(ENVIRONMENTS))
def test_every_entry_resolves(env_id):
    entry = ENVIRONMENTS[env_id]
    assert entry.id == env_id
    rule = entry.build_rule()
    assert rule is None or isinstance(rule, Buildability)
    assert (entry.step_reward, entry.goal_reward) == (DEFAULT_STEP_REWARD, DEFAULT_GOAL_REWARD)


def test_the_grid_floors_are_the_smallest_world_it_builds():
    side = least_side()
    WorldSpec.from_config(
        CraftingLayout((), (), (), None), {"world_size.width": side, "world_size.height": side}
    )
    with pytest.raises(EnvironmentConfigError):
        WorldSpec.from_config(
            CraftingLayout((), (), (), None), {"world_size.width": side - 1, "world_size.height": side}
        )
    assert GRID.floors(POGO) == {"world_size.width": side, "world_size.height": side}


def test_the_grid_says_why_a_task_cannot_be_built():
    settings = {"recipe.trees": 1}
    fits = {"world_size.width": 5, "world_size.height": 5, "trees.env": 2}
    assert GRID.unrealisable(POGO, settings, fits) is None
    crowded = {**fits, "trees.env": 9}  # 9 free cells, one the agent's
    assert "do not fit" in (GRID.unrealisable(POGO, settings, crowded) or "")
    # a layout refused whatever the task (no world_size class) is no task's fault
    assert GRID.unrealisable(POGO[1:], settings, crowded) is None


def test_the_panda_declares_its_goal_tolerances_and_agclc_check_accepts_them():
    text = example_path(PANDA_ID).read_text()
    assert "max_steps = 100;" in text
    tolerances = "max_steps = 100;\n  reach_radius = 5;\n  grasp_tolerance = 5;\n  place_tolerance = 5.5;"
    result = check_source(text.replace("max_steps = 100;", tolerances), "panda.agcl")
    assert result.ok and not result.diagnostics, result.diagnostics
    settings = result.model.environment.settings_dict()
    assert (settings["reach_radius"], settings["grasp_tolerance"], settings["place_tolerance"]) == (5, 5, 5.5)
    typo = check_source(text.replace("max_steps = 100;", "grasp_tolerence = 5;"), "panda.agcl")
    assert [d.code for d in typo.diagnostics] == ["E019"]
    assert "grasp_tolerance" in " ".join(typo.diagnostics[0].hints)
