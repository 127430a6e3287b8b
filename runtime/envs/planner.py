"""A scripted expert for the crafting world: breadth-first search over poses on the true grid.

It reads the state of a `CraftingEnv` (grid, pose, inventory), so it is a tool for tests, demos and sanity
checks (is a task solvable, how many steps does it take), never a learner. `plan_to_face` returns the shortest
forward/left/right sequence that ends facing a cell of a given class; `pogo_stick_actions` chains those into
the pogo-stick recipe: collect the recipe's items one by one, then craft at the station.
"""

from __future__ import annotations

import statistics
from collections import deque

import numpy as np

from agcl_dsl.layout import CraftingLayout
from runtime.envs.single import CraftingEnv
from runtime.envs.world import BREAK, CRAFT, EMPTY, FORWARD, HEADING_DX, HEADING_DY, LEFT, RIGHT

Pose = tuple[int, int, int]


def plan_to_face(grid: np.ndarray, pose: Pose, code: int) -> list[int] | None:
    """Shortest action list from `pose` to a pose facing a cell holding `code`; None when unreachable."""
    parents: dict[Pose, tuple[Pose, int] | None] = {pose: None}
    queue = deque([pose])
    while queue:
        x, y, h = current = queue.popleft()
        if grid[y + HEADING_DY[h], x + HEADING_DX[h]] == code:
            actions: list[int] = []
            node = parents[current]
            while node is not None:
                current, action = node
                actions.append(action)
                node = parents[current]
            return actions[::-1]
        fx, fy = x + int(HEADING_DX[h]), y + int(HEADING_DY[h])
        successors = [((x, y, (h - 1) % 4), LEFT), ((x, y, (h + 1) % 4), RIGHT)]
        if grid[fy, fx] == EMPTY:
            successors.append(((fx, fy, h), FORWARD))
        for nxt, action in successors:
            if nxt not in parents:
                parents[nxt] = (current, action)
                queue.append(nxt)
    return None


def pogo_stick_actions(env: CraftingEnv) -> list[int]:
    """Run the expert on `env` (stepping it) and return the actions it took: collect the recipe, then craft.

    Raises RuntimeError when the world makes the recipe impossible (an item or the station is missing or
    walled in).
    """
    layout = env.layout
    if layout.station is None:
        raise RuntimeError("the layout has no craft station")
    steps = [(layout.object_classes.index(name) + 1, BREAK) for name, n in layout.recipe for _ in range(n)]
    steps.append((layout.object_classes.index(layout.station) + 1, CRAFT))
    taken: list[int] = []
    for code, final in steps:
        path = plan_to_face(env.grid, env.pose, code)
        if path is None:
            raise RuntimeError(f"no reachable cell holds {layout.object_classes[code - 1]!r}")
        for action in (*path, final):
            env.step(action)
            taken.append(action)
    return taken


def expert_lengths(config: dict[str, float], seeds: range, layout: CraftingLayout) -> list[int]:
    """Episode lengths of the expert on `config`, one per seed (stream 0)."""
    lengths = []
    for seed in seeds:
        env = CraftingEnv(layout, config, max_steps=10_000, seed=seed)
        env.reset()
        lengths.append(len(pogo_stick_actions(env)))
    return lengths


def main() -> None:
    """`python -m runtime.envs.planner`: how many steps the expert needs on the pogo-stick target."""
    from runtime.envs.speed import CLASSES, TARGET

    lengths = expert_lengths(TARGET, range(200), CraftingLayout.from_classes(CLASSES))
    print(
        f"expert on the 12x12 target, 200 seeds: median {statistics.median(lengths)} steps, "
        f"min {min(lengths)}, max {max(lengths)}"
    )


if __name__ == "__main__":
    main()
