"""How sparse a plan's reward is: a uniformly random policy's success on every task of a plan, printed.

    PYTHONPATH=$PWD .venv/bin/python bench/random_success.py PLAN.json [--episodes 64] [--max-steps N]
        [--env-id ID] [--seed 0]

For each task of the plan (sources and target, in stage order) the task's env × DFA product
(`runtime.train.make_product_env`, as training builds it) is stepped with uniform random actions until
`--episodes` episodes have ended (the sub-envs are reset as they finish); printed: the share that reached an
accepting DFA node, the mean length of the successful ones, and the mean number of events per episode.
`--max-steps` replaces the plan's episode length, `--env-id` its env (e.g. the Turtlebot's kinematic
surrogate, which fires the same events as the PyBullet world, to save time). A DQN agent's first successes
come from ε-greedy exploration, so a task a random policy almost never solves gives its learner no goal
reward to learn from within a small budget.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agcl_dsl.plan import load_plan  # noqa: E402
from bench.plan_tasks import tasks_in_order  # noqa: E402
from runtime.train import make_product_env  # noqa: E402

NUM_ENVS = 16


def random_success(spec, episodes: int, seed: int) -> tuple[float, float, float]:
    env = make_product_env(spec, NUM_ENVS, seed)
    rng = np.random.default_rng(seed)
    env.reset()
    wins, lengths, events, done = 0, [], [], 0
    steps = np.zeros(NUM_ENVS, dtype=np.int64)
    fired = np.zeros(NUM_ENVS, dtype=np.int64)
    while done < episodes:
        out = env.step(rng.integers(env.num_actions, size=NUM_ENVS))
        steps += 1
        fired += out.event >= 0
        for i in np.flatnonzero(out.done)[: episodes - done].tolist():
            done += 1
            events.append(int(fired[i]))
            if out.success[i]:
                wins += 1
                lengths.append(int(steps[i]))
        steps[out.done], fired[out.done] = 0, 0
    return wins / episodes, float(np.mean(lengths)) if lengths else float("nan"), float(np.mean(events))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("plan", type=Path)
    parser.add_argument("--episodes", type=int, default=64)
    parser.add_argument("--max-steps", type=int, default=None)
    parser.add_argument("--env-id", default=None)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    header = ("task", "max_steps", "random success", "mean length (won)", "events/episode")
    print(f"{header[0]:<8} {header[1]:>9} {header[2]:>15} {header[3]:>18} {header[4]:>15}")
    for spec in tasks_in_order(load_plan(args.plan)):
        settings = dict(spec.settings)
        if args.max_steps is not None:
            settings["max_steps"] = args.max_steps
        spec = dataclasses.replace(
            spec, settings=tuple(sorted(settings.items())), env_id=args.env_id or spec.env_id
        )
        share, length, events = random_success(spec, args.episodes, args.seed)
        steps = settings.get("max_steps", "default")
        print(f"{spec.vertex_id:<8} {steps!s:>9} {share:>15.3f} {length:>18.1f} {events:>15.2f}")


if __name__ == "__main__":
    main()
