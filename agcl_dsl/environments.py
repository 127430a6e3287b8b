"""The catalogue of environment ids the runtime provides (an unknown id is a warning at check time)."""

from __future__ import annotations

KNOWN_ENVIRONMENTS: tuple[str, ...] = (
    "agcl/Crafting-v0",
    "agcl/Turtlebot-v0",
    "agcl/PandaPickPlace-v0",
)
