"""How often a trained network fires an event in fresh episodes of other worlds: a transfer diagnostic.

    PYTHONPATH=$PWD nice -n 10 .venv/bin/python bench/event_rates.py PLAN.json \
        --checkpoint RUN/checkpoints/n2.pt --task n2 --event pick \
        --world world_size=28,objects.count=1 --world world_size=40,objects.count=2 \
        [--episodes 96] [--eps 0.05] [--seed 7]

Task `--task` of the plan (its env × DFA product, as `agcl run` builds it) is built once per `--world`, its
initial state updated with the world's `PARAM=VALUE` pairs (`world_size=S` sets every `world_size.*`
parameter to S), and the network of `--checkpoint` acts in it ε-greedily (`--eps`; 0: greedy) in 16
sub-envs until `--episodes` episodes have finished. Printed per world: the episodes, those in which the env
fired `--event` at least once, and those the task counted a success. Seeded (`--seed` for the env and the
ε draws): the same command prints the same numbers. Used in docs/RESULTS.md to show whether a pick learned
with one cube carries over to more cubes and larger boxes.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agcl_dsl.plan import load_plan  # noqa: E402
from runtime.checkpoints import load_checkpoint  # noqa: E402
from runtime.dqn import epsilon_greedy, network_from_state  # noqa: E402
from runtime.schedule import task_specs  # noqa: E402
from runtime.train import TaskSpec, make_product_env  # noqa: E402

SUB_ENVS = 16


def world(spec: TaskSpec, pairs: str) -> TaskSpec:
    """`spec` with its initial state updated by "PARAM=VALUE,..." (`world_size=S`: every world_size.*)."""
    initial = dict(spec.initial)
    for pair in pairs.split(","):
        key, _, value = pair.partition("=")
        keys = [k for k in initial if k.startswith(f"{key}.")] if "." not in key else [key]
        if not keys or any(k not in initial for k in keys):
            raise SystemExit(f"the task has no parameter {key!r}; it has {', '.join(sorted(initial))}")
        initial.update(dict.fromkeys(keys, float(value)))
    return dataclasses.replace(spec, initial=tuple(sorted(initial.items())))


def rates(
    spec: TaskSpec, network: dict, event: int, episodes: int, eps: float, seed: int
) -> tuple[int, int, int]:
    """(episodes, episodes that fired `event`, successes) of `network` acting ε-greedily in `spec`."""
    net = network_from_state(network)
    env = make_product_env(spec, SUB_ENVS, seed)
    rng = np.random.default_rng([seed, 5])
    obs = env.reset()
    fired = np.zeros(SUB_ENVS, dtype=bool)
    done = hits = wins = 0
    while done < episodes:
        with torch.no_grad():
            actions = epsilon_greedy(net, obs, eps, env.num_actions, rng)
        out = env.step(actions)
        fired |= out.event == event
        for e in np.flatnonzero(out.done).tolist():
            done, hits, wins = done + 1, hits + int(fired[e]), wins + int(out.success[e])
            fired[e] = False
        obs = out.obs
    base = getattr(env, "env", None)
    if hasattr(base, "close"):
        base.close()
    return done, hits, wins


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("plan", type=Path)
    parser.add_argument("--checkpoint", type=Path, required=True)
    parser.add_argument("--task", required=True)
    parser.add_argument("--event", required=True)
    parser.add_argument("--world", action="append", required=True, metavar="PARAM=VALUE,...")
    parser.add_argument("--episodes", type=int, default=96)
    parser.add_argument("--eps", type=float, default=0.05)
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args(argv)
    spec = task_specs(load_plan(args.plan))[args.task]
    network = load_checkpoint(args.checkpoint).network
    names = make_product_env(spec, 1, 0).env.event_names
    if args.event not in names:
        raise SystemExit(f"no event {args.event!r}; the env fires {', '.join(names)}")
    print(f"{args.checkpoint} on {args.task}, ε = {args.eps:g}, event {args.event}")
    for pairs in args.world:
        done, hits, wins = rates(
            world(spec, pairs), network, names.index(args.event), args.episodes, args.eps, args.seed
        )
        print(f"{pairs:<40} episodes {done:>4}  with {args.event} {hits:>4}  successes {wins:>4}", flush=True)


if __name__ == "__main__":
    main()
