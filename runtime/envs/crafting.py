"""The crafting gridworld of the paper's pogo-stick experiment: layout, single env and vectorised env.

One import point for the three pieces (each lives in its own module): `CraftingLayout` (agcl_dsl.layout),
`CraftingEnv` (runtime.envs.single, registered with gymnasium as "agcl/Crafting-v0") and `CraftingVecEnv`
with its `EnvStep` and `CraftingSnapshot` (runtime.envs.vector).
"""

from __future__ import annotations

from agcl_dsl.layout import CraftingLayout, WorldSpec
from runtime.envs.single import CraftingEnv
from runtime.envs.vector import CraftingSnapshot, CraftingVecEnv, EnvStep

__all__ = ["CraftingEnv", "CraftingLayout", "CraftingSnapshot", "CraftingVecEnv", "EnvStep", "WorldSpec"]
