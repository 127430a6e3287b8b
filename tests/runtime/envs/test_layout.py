"""CraftingLayout and WorldSpec: slot order from the plan's classes, recipe settings, config errors."""

from __future__ import annotations

import pytest

from agcl_dsl.layout import CraftingLayout, WorldSpec
from agcl_dsl.plan import PlanClass
from runtime.envs.errors import EnvironmentConfigError

from .worlds import LAYOUT, POGO_CLASSES, world_config


def test_layout_follows_plan_class_order():
    assert LAYOUT.object_classes == ("trees", "rocks", "crafting_table", "gems")
    assert LAYOUT.inventory_classes == ("trees", "rocks", "gems")
    assert LAYOUT.collectable == ("trees", "rocks", "gems")
    assert LAYOUT.event_names == ("collect trees", "collect rocks", "collect gems", "craft")
    assert LAYOUT.recipe == (("trees", 2), ("rocks", 1))
    assert LAYOUT.station == "crafting_table"
    assert LAYOUT.observation_size == 8 * 5 + 3
    labels = LAYOUT.observation_labels()
    assert len(labels) == LAYOUT.observation_size
    assert labels[:5] == ("beam0.trees", "beam0.rocks", "beam0.crafting_table", "beam0.gems", "beam0.wall")
    assert labels[-3:] == ("inv.trees", "inv.rocks", "inv.gems")


def test_recipe_and_station_settings():
    layout = CraftingLayout.from_classes(POGO_CLASSES, {"recipe.gems": 1, "recipe.trees": 0})
    assert layout.recipe == (("gems", 1),)
    with pytest.raises(EnvironmentConfigError, match="recipe needs"):
        CraftingLayout.from_classes(POGO_CLASSES, {"recipe.crafting_table": 1})
    for bad in (-1, 1.5, float("inf"), float("nan"), "two", True):
        with pytest.raises(EnvironmentConfigError, match="whole number"):
            CraftingLayout.from_classes(POGO_CLASSES, {"recipe.trees": bad})
    with pytest.raises(EnvironmentConfigError, match="craft station 'anvil'"):
        CraftingLayout.from_classes(POGO_CLASSES, {"craft_station": "anvil"})


def test_no_station_class_disables_crafting():
    classes = (PlanClass("world_size", False, ("width", "height")), PlanClass("trees", False, ("env", "inv")))
    layout = CraftingLayout.from_classes(classes)
    assert layout.station is None
    assert layout.event_names == ("collect trees", "craft")


def test_missing_world_size_is_an_error():
    with pytest.raises(EnvironmentConfigError, match="world_size"):
        CraftingLayout.from_classes(POGO_CLASSES[1:])


def test_world_spec_rounds_noisy_values_and_defaults_missing_counts():
    config = world_config(8.4, 9.6, trees=2.51, rocks=-0.3, trees_inv=1)
    spec = WorldSpec.from_config(LAYOUT, config)
    assert (spec.width, spec.height) == (8, 10)
    assert spec.counts == (3, 0, 0, 0)
    assert spec.inventory == (1, 0, 0)


@pytest.mark.parametrize(
    ("config", "message"),
    [
        ({"world_size.width": 6.0}, "world_size.height"),
        (world_config(2, 6), "too small"),
        (world_config(4, 4, trees=4), "do not fit"),
        ({**world_config(6, 6), "trees.env": "many"}, "must be a number"),
    ],
)
def test_world_spec_errors(config, message):
    with pytest.raises(EnvironmentConfigError, match=message):
        WorldSpec.from_config(LAYOUT, config)
