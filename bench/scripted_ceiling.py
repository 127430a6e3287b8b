"""The scripted ceiling of a robot plan: how often a controller that knows the world completes each task.

    PYTHONPATH=$PWD .venv/bin/python bench/scripted_ceiling.py PLAN.json [--episodes 32] [--seed 0]
        [--env-id ID] [--num-envs 8]

For each task of the plan (sources and target, in stage order) the task's env × DFA product
(`runtime.train.make_product_env`, as training builds it, its horizon `max_steps` included) is stepped with
the scripted controller of `runtime.envs.controllers` (`TaskController`: the Turtlebot drives to the nearest
object whose event brings the DFA one letter closer to the task's goal; the Panda reaches, picks and places)
until `--episodes` episodes have ended; printed per task: the share that reached the task's goal, the mean
length of the successful ones (env steps) and the longest. A learner's success rate is read against this
ceiling, not against 1: a task the controller completes in 95 % of its episodes within the horizon cannot be
expected of DQN at 100 %. `--env-id` replaces the plan's env (the Turtlebot's kinematic surrogate fires the
same events as the PyBullet world and is faster).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agcl_dsl.plan import load_plan  # noqa: E402
from bench.plan_tasks import tasks_in_order  # noqa: E402
from runtime.envs.controllers import TaskController  # noqa: E402
from runtime.train import TaskSpec, make_product_env  # noqa: E402


@dataclass(frozen=True, slots=True)
class Ceiling:
    task: str
    episodes: int
    success: float  # share of episodes that reached the task's goal
    mean_length: float  # of the successful ones; nan when none
    max_length: int  # of the successful ones; 0 when none


def scripted_ceiling(spec: TaskSpec, episodes: int, seed: int, num_envs: int = 8) -> Ceiling:
    """The scripted controller's success on task `spec` over `episodes` episodes (deterministic in seed)."""
    env = make_product_env(spec, num_envs, seed)
    controller = TaskController(env)
    env.reset()
    wins: list[int] = []
    done = 0
    while done < episodes:
        out = env.step(controller.act())
        for i in np.flatnonzero(out.done)[: episodes - done].tolist():
            done += 1
            if out.success[i]:
                wins.append(int(out.episode_length[i]))
        controller.restart(out.done)
    close = getattr(getattr(env, "env", None), "close", None)
    if close is not None:
        close()
    mean = float(np.mean(wins)) if wins else float("nan")
    return Ceiling(spec.vertex_id, episodes, len(wins) / episodes, mean, max(wins, default=0))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("plan", type=Path)
    parser.add_argument("--episodes", type=int, default=32)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--env-id", default=None)
    parser.add_argument("--num-envs", type=int, default=8)
    args = parser.parse_args(argv)
    header = ("task", "max_steps", "episodes", "scripted success", "mean length", "max")
    print(f"{header[0]:<8} {header[1]:>9} {header[2]:>8} {header[3]:>16} {header[4]:>11} {header[5]:>5}")
    for spec in tasks_in_order(load_plan(args.plan)):
        if args.env_id is not None:
            spec = dataclasses.replace(spec, env_id=args.env_id)
        c = scripted_ceiling(spec, args.episodes, args.seed, args.num_envs)
        steps = dict(spec.settings).get("max_steps", "default")
        print(
            f"{c.task:<8} {steps!s:>9} {c.episodes:>8} {c.success:>16.3f} {c.mean_length:>11.1f} "
            f"{c.max_length:>5}"
        )


if __name__ == "__main__":
    main()
