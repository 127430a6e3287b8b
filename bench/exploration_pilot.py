"""One task of a plan learned from scratch under the exploration levers, per seed: a pilot measurement.

    PYTHONPATH=$PWD nice -n 10 .venv/bin/python bench/exploration_pilot.py PLAN.json --task n5
        [--budget 60000] [--seeds 0,1,2] [--set OPTION=VALUE ...] [--env-set SETTING=VALUE ...] [--out DIR]
        [--init RUN/checkpoints/TASK.pt]

Task `--task` of the plan (its env × DFA product, as `agcl run` builds it) is trained by `runtime.train`
from scratch, or with `--init` from the trained network of a checkpoint (a transferred start, as a
successor of that task with one source would start: ε from `eps_start_transfer`), with the plan's
training options with `--set` DQN options over them and `--env-set` environment settings such as
`action_repeat=4` over the plan's, for `--budget` interactions (env steps) per seed, against the plan's
threshold for it (`source_threshold` for a source, `threshold` for the target), without the plateau stop,
so every seed runs until the threshold or the budget. Printed per seed: the interactions when the
threshold first held (or "-"), the episodes, the final and the best rolling success, the gradient steps
and the training's wall time (with `--set hindsight=true` also the relabelled episodes); the same command
gives the same numbers (wall time aside). With `--out DIR`, each seed's trained network is kept as a run
directory DIR/seed-S (run.json and checkpoints/TASK.pt, as `agcl run` writes them), so `agcl render PLAN
--run DIR/seed-S --task TASK` draws it (unless `--env-set` changed the env: the render builds the plan's).

The rolling success over the last `window` *finished* episodes favours short episodes: with 16 sub-envs a
success that ends at step 40 finishes several times while a failure runs its 300 steps, so that rate can
stand well above the share of fresh episodes the policy completes. `--evaluate N` measures the latter after
training: N fresh episodes (rounds of one episode in every sub-env, each sub-env's first episode counted,
seeded apart from training) of the trained network, greedy and ε-greedy at `eps_end`; `--from-runs DIR`
evaluates the networks an earlier `--out DIR` kept instead of training again.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import sys
from pathlib import Path
from typing import Any

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agcl_dsl.plan import load_plan  # noqa: E402
from runtime.checkpoints import checkpoint_path, load_checkpoint, save_checkpoint  # noqa: E402
from runtime.dqn import (
    DQNConfig,  # noqa: E402
    network_from_state,  # noqa: E402
)
from runtime.manifest import write_manifest  # noqa: E402
from runtime.schedule import task_seed, task_specs  # noqa: E402
from runtime.train import TaskJob, TaskSpec, make_product_env, train_task  # noqa: E402


def _value(text: str) -> Any:
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            continue
    return text


def _pairs(items: list[str]) -> dict[str, Any]:
    out = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep:
            raise SystemExit(f"expected KEY=VALUE, not {item!r}")
        out[key.strip()] = _value(text.strip())
    return out


def pilot(
    plan_path: Path,
    task: str,
    budget: int,
    seed: int,
    options: dict[str, Any],
    env_settings: dict[str, Any],
    out: Path | None = None,
    keep: bool = False,
    init: Path | None = None,
) -> Any:
    """Train `task` of the plan once (see the module docstring); deterministic in its arguments: its result,
    or (result, network) with `keep`. With `out`, the outcome is kept there as a run directory."""
    plan = load_plan(plan_path)
    spec = _spec(plan_path, task, env_settings)
    config = DQNConfig.from_options({**dict(plan.training.options), **options})
    threshold = plan.training.threshold if spec.is_target else plan.training.source_threshold
    start = None if init is None else load_checkpoint(init).network
    job = TaskJob(spec, config, threshold, budget, task_seed(seed, task), start)
    outcome = train_task(job)
    if out is not None:
        digest = hashlib.sha256(plan_path.read_bytes()).hexdigest()
        write_manifest(out, {"plan_sha256": digest, "seed": seed, "budget": budget, "scratch": init is None})
        save_checkpoint(out, outcome)
    return (outcome.result, outcome.network) if keep else outcome.result


def _spec(plan_path: Path, task: str, env_settings: dict[str, Any]) -> TaskSpec:
    """Task `task` of the plan, its environment settings updated with `env_settings`."""
    spec = task_specs(load_plan(plan_path))[task]
    return dataclasses.replace(spec, settings=tuple(sorted({**dict(spec.settings), **env_settings}.items())))


def evaluate(spec: TaskSpec, network: dict[str, Any], episodes: int, seed: int, eps: float) -> float:
    """The share of `episodes` fresh episodes of `spec` that `network` completes acting ε-greedily with `eps`
    (0: greedy): rounds of one episode per sub-env, the first episode of every sub-env counted."""
    net = network_from_state(network)
    env = make_product_env(spec, 16, seed)
    rng = np.random.default_rng([seed, 3])
    wins = counted = 0
    while counted < episodes:
        obs = env.reset()
        first = np.full(env.num_envs, -1, dtype=np.int64)  # −1: running; else 0/1, its first episode's end
        while (first < 0).any():
            with torch.no_grad():
                greedy = net(torch.from_numpy(obs)).argmax(1).numpy()
            explore = rng.random(env.num_envs) < eps
            actions = np.where(explore, rng.integers(env.num_actions, size=env.num_envs), greedy)
            out = env.step(actions)
            ended = out.done & (first < 0)
            first[ended] = out.success[ended]
            obs = out.obs
        take = min(env.num_envs, episodes - counted)
        wins += int(first[:take].sum())
        counted += take
    base = getattr(env, "env", None)
    if hasattr(base, "close"):
        base.close()
    return wins / episodes


def options_label(config: DQNConfig, given: dict[str, Any], env_settings: dict[str, Any]) -> str:
    """The DQN options that differ from their defaults in `config` (the plan's options with `given`, the
    --set ones, over them), each marked "(plan)" unless --set gave it, then the --env-set settings; "default"
    when there are none. What a pilot trained with, not only what its command line said."""
    default = DQNConfig()
    names = [f.name for f in dataclasses.fields(config)]
    changed = [k for k in names if getattr(config, k) != getattr(default, k)]
    words = [f"{k}={_text(getattr(config, k))}{'' if k in given else ' (plan)'}" for k in changed]
    words += [f"{k}={v}" for k, v in env_settings.items()]
    return " ".join(words) or "default"


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, tuple):
        return ",".join(map(str, value))
    return str(value)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("plan", type=Path)
    parser.add_argument("--task", required=True)
    parser.add_argument("--budget", type=int, default=60_000)
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--set", action="append", default=[], metavar="OPTION=VALUE")
    parser.add_argument("--env-set", action="append", default=[], metavar="SETTING=VALUE")
    parser.add_argument("--out", type=Path, help="keep each seed's network as a run directory DIR/seed-S")
    parser.add_argument(
        "--evaluate", type=int, default=0, metavar="N", help="N fresh episodes after training"
    )
    parser.add_argument(
        "--init", type=Path, metavar="CHECKPOINT", help="start from this task checkpoint's network"
    )
    parser.add_argument("--from-runs", type=Path, metavar="DIR", help="evaluate DIR/seed-S, do not train")
    args = parser.parse_args(argv)
    options, env_settings = _pairs(args.set), _pairs(args.env_set)
    config = DQNConfig.from_options({**dict(load_plan(args.plan).training.options), **options})
    label = options_label(config, options, env_settings)
    label += "" if args.init is None else f", from {args.init}"
    print(f"task {args.task}, budget {args.budget:,} interactions, {label}")
    head = ("seed", "threshold at", "episodes", "final", "best", "updates", "wall s")
    line = f"{head[0]:>4} {head[1]:>12} {head[2]:>8} {head[3]:>6} {head[4]:>6} {head[5]:>8} {head[6]:>7}"
    line += " relabelled" if config.hindsight else ""
    print(line + ("  fresh: greedy  ε-greedy" if args.evaluate else ""))
    for seed in (int(s) for s in args.seeds.split(",")):
        if args.from_runs is not None:
            outcome = load_checkpoint(checkpoint_path(args.from_runs / f"seed-{seed}", args.task))
            res, network = outcome.result, outcome.network
        else:
            out = None if args.out is None else args.out / f"seed-{seed}"
            res, network = pilot(
                args.plan, args.task, args.budget, seed, options, env_settings, out, keep=True, init=args.init
            )
        best = max((p.success for p in res.curve), default=0.0)
        at = f"{res.threshold_interactions:,}" if res.threshold_interactions is not None else "-"
        text = (
            f"{seed:>4} {at:>12} {res.episodes:>8} {res.final_success:>6.3f} {best:>6.3f} {res.updates:>8} "
            f"{res.wall_time_s:>7.1f}"
        )
        text += f" {res.relabelled_episodes:>9}" if config.hindsight else ""
        if args.evaluate:
            spec = _spec(args.plan, args.task, env_settings)
            eval_seed = task_seed(seed, f"{args.task}/evaluation")
            greedy = evaluate(spec, network, args.evaluate, eval_seed, 0.0)
            noisy = evaluate(spec, network, args.evaluate, eval_seed, config.eps_end)
            text += f"  {greedy:>13.3f} {noisy:>9.3f}"
        print(text, flush=True)


if __name__ == "__main__":
    main()
