"""Steps per second of the envs, single and vectorised: `python -m runtime.envs.speed [--env turtlebot]`.

Random actions on the target world — the pogo-stick task (12×12 cells or 4×4 m, 4 trees, 2 rocks, 1 table,
2 gems) for "crafting", "turtlebot" (PyBullet) and "surrogate" (its kinematic surrogate), the 50 cm box with 3
cubes for "panda" — finished episodes reset as training does. Each configuration is timed `repeats` times,
interleaved (single, 16, 64, 256, 1024, single, …) so a busy neighbour affects all of them alike; median, min
and max are printed.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from agcl_dsl.plan import PlanClass
from runtime.envs.bullet_turtlebot import TurtlebotEnv, TurtlebotVecEnv
from runtime.envs.crafting import CraftingEnv, CraftingLayout, CraftingVecEnv
from runtime.envs.panda import TARGET_CONFIG as PANDA_TARGET
from runtime.envs.panda import PandaLayout, PandaPickPlaceEnv, PandaPickPlaceVecEnv
from runtime.envs.turtlebot import SurrogateTurtlebotEnv, SurrogateTurtlebotVecEnv

CLASSES = (
    PlanClass("world_size", False, ("width", "height")),
    PlanClass("trees", False, ("env", "inv")),
    PlanClass("rocks", False, ("env", "inv")),
    PlanClass("crafting_table", False, ("env",)),
    PlanClass("gems", True, ("env", "inv")),
)
COUNTS = {"trees.env": 4.0, "rocks.env": 2.0, "crafting_table.env": 1.0, "gems.env": 2.0}
TARGET = {"world_size.width": 12.0, "world_size.height": 12.0, **COUNTS}
TURTLEBOT_TARGET = {"world_size.width": 4.0, "world_size.height": 4.0, **COUNTS}
ENVS: dict[str, tuple[Any, Any, dict[str, float], Callable[[], Any]]] = {
    # name → (single env, vectorised env, target config, layout)
    "crafting": (CraftingEnv, CraftingVecEnv, TARGET, lambda: CraftingLayout.from_classes(CLASSES)),
    "turtlebot": (
        TurtlebotEnv,
        TurtlebotVecEnv,
        TURTLEBOT_TARGET,
        lambda: CraftingLayout.from_classes(CLASSES),
    ),
    "surrogate": (
        SurrogateTurtlebotEnv,
        SurrogateTurtlebotVecEnv,
        TURTLEBOT_TARGET,
        lambda: CraftingLayout.from_classes(CLASSES),
    ),
    "panda": (PandaPickPlaceEnv, PandaPickPlaceVecEnv, PANDA_TARGET, PandaLayout),
}


def single_rate(env_name: str, steps: int, seed: int = 0) -> float:
    """Steps/s of one env behind the gymnasium API."""
    single, _, config, layout = ENVS[env_name]
    env = single(layout(), config, seed=seed)
    actions = np.random.default_rng(seed).integers(env.action_space.n, size=steps).tolist()
    env.reset()
    start = time.perf_counter()
    for a in actions:
        if env.step(a)[3]:
            env.reset()
    return steps / (time.perf_counter() - start)


def vector_rate(env_name: str, num_envs: int, steps: int, seed: int = 0) -> float:
    """Env steps/s (summed over sub-envs) of the vectorised env with `num_envs` envs."""
    _, vector, config, layout = ENVS[env_name]
    env = vector(layout(), config, num_envs, seed)
    actions = np.random.default_rng(seed).integers(
        env.num_actions, size=(max(1, steps // num_envs), num_envs)
    )
    env.reset()
    start = time.perf_counter()
    for a in actions:
        out = env.step(a)
        if out.truncated.any():
            env.reset_where(out.truncated)
    return actions.size / (time.perf_counter() - start)


def measure(
    env_name: str, sizes: tuple[int, ...], steps: int, repeats: int, vector_factor: int = 10
) -> dict[str, list[float]]:
    runs: dict[str, Callable[[], float]] = {"single": lambda: single_rate(env_name, steps)}
    for n in sizes:
        runs[f"vector {n}"] = lambda n=n: vector_rate(env_name, n, steps * vector_factor)
    rates: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeats):
        for name, run in runs.items():
            rates[name].append(run())
    return rates


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", choices=sorted(ENVS), default="crafting")
    parser.add_argument("--sizes", type=int, nargs="+", default=[16, 64, 256, 1024])
    parser.add_argument("--steps", type=int, default=30_000, help="single-env steps per timing (x10 vector)")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    print(f"{'env':<12} {'median steps/s':>15} {'min':>12} {'max':>12}")
    for name, values in measure(args.env, tuple(args.sizes), args.steps, args.repeats).items():
        print(f"{name:<12} {statistics.median(values):>15,.0f} {min(values):>12,.0f} {max(values):>12,.0f}")


if __name__ == "__main__":
    main()
