"""Sample efficiency: interactions to the target threshold for the graph curriculum, the sequence curriculum
and learning from scratch, over several seeds (mean ± std, censored runs marked, not dropped).

    .venv/bin/python bench/curriculum.py [--seeds 5] [--budget 300000] [--workers 2] [--out runs/bench]

The graph plan is `examples/pogo_stick.agcl` compiled as written; the sequence plan is the same text with
its curriculum kind switched, compiled through the compiler API (`--example` picks another file). Scratch
is the target alone with the same DQN (`runtime.baselines.scratch`). Time-to-threshold counts the source
tasks' interactions; a run that never reaches the threshold within `--budget` is censored and enters the
mean at its lower bound (the interactions it spent), marked with `*`. Each run writes DIR/<method>-<seed>/
results.json like `agcl run`. Runs go to a spawn process pool; every run itself is single-process and
deterministic in its seed, so the numbers do not depend on --workers.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import dataclasses
import hashlib
import json
import multiprocessing
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from runtime.dqn import DQNConfig  # noqa: E402
from runtime.executor import RunSettings, execute  # noqa: E402
from runtime.results import build_results, write_all  # noqa: E402
from solver.plan import Plan, dump_plan, load_plan  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
METHODS = ("graph", "sequence", "scratch")


def compile_kind(example: Path, kind: str) -> Plan:
    """The example compiled with its curriculum kind set to `kind` (the checked model, kind replaced)."""
    from agcl_dsl.frontend import load_model
    from solver.compile import compile_model

    model = load_model(example)
    model = dataclasses.replace(model, curriculum=dataclasses.replace(model.curriculum, kind=kind))
    return compile_model(model, seed=0).plan


def one_run(plan_path: Path, method: str, seed: int, budget: int, out_dir: Path, overrides: dict) -> dict:
    plan = load_plan(plan_path)
    config = DQNConfig.from_options({**dict(plan.training.options), **overrides})
    settings = RunSettings(budget=budget, seed=seed, scratch=method == "scratch", workers=1)
    start = time.perf_counter()
    outcome = execute(plan, out_dir, settings, config)
    run = {
        "seed": seed,
        "budget": budget,
        "scratch": settings.scratch,
        "executor": "local",
        "workers": 1,
        "resumed": list(outcome.resumed),
    }
    sha = hashlib.sha256(plan_path.read_bytes()).hexdigest()
    doc = build_results(plan, sha, outcome.order, outcome.outcomes, run, config, time.perf_counter() - start)
    write_all(out_dir, doc, outcome.order, outcome.outcomes)
    return {"method": method, "seed": seed, **doc["target"], "curriculum": doc["curriculum_interactions"]}


def fmt(values: list[float]) -> str:
    mean = statistics.fmean(values)
    std = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{mean:,.0f} ± {std:,.0f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--example", type=Path, default=ROOT / "examples" / "pogo_stick.agcl")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--budget", type=int, default=300_000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--methods", default=",".join(METHODS))
    parser.add_argument("--out", type=Path, default=ROOT / "runs" / "bench_curriculum")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="OPTION=VALUE",
        help="override a DQN option (runtime.dqn.DQNConfig) in every run",
    )
    args = parser.parse_args(argv)
    overrides = dict(item.split("=", 1) for item in args.set)
    methods = [m for m in args.methods.split(",") if m]
    args.out.mkdir(parents=True, exist_ok=True)
    plans = {}
    for kind in ("graph", "sequence"):
        if kind in methods or (kind == "graph" and "scratch" in methods):
            plans[kind] = args.out / f"plan-{kind}.json"
            dump_plan(compile_kind(args.example, kind), plans[kind])
    jobs = [(plans["graph" if m == "scratch" else m], m, s) for m in methods for s in range(args.seeds)]
    ctx = multiprocessing.get_context("spawn")
    rows = []
    with cf.ProcessPoolExecutor(max_workers=args.workers, mp_context=ctx) as pool:
        futures = [
            pool.submit(one_run, p, m, s, args.budget, args.out / f"{m}-{s}", overrides) for p, m, s in jobs
        ]
        for fut in cf.as_completed(futures):
            row = fut.result()
            rows.append(row)
            mark = "*" if row["censored"] else ""
            print(
                f"  {row['method']:>8} seed {row['seed']}: {row['time_to_threshold']:,}{mark} "
                f"(curriculum {row['curriculum']:,})",
                flush=True,
            )
    threshold = load_plan(next(iter(plans.values()))).training.threshold
    print(f"\noverrides: {overrides or 'none'}")
    print(
        f"\n{args.example.name}: interactions to {threshold.metric} >= {threshold.value} over the last "
        f"{threshold.window} episodes, budget {args.budget:,}, seeds 0..{args.seeds - 1} (* = censored)"
    )
    print("| method | reached | mean ± std | per seed |\n|---|---|---|---|")
    means = {}
    for m in methods:
        mine = sorted((r for r in rows if r["method"] == m), key=lambda r: r["seed"])
        values = [r["time_to_threshold"] for r in mine]
        means[m] = statistics.fmean(values)
        per_seed = ", ".join(f"{r['time_to_threshold']:,}{'*' if r['censored'] else ''}" for r in mine)
        reached = sum(not r["censored"] for r in mine)
        print(f"| {m} | {reached}/{len(mine)} | {fmt(values)} | {per_seed} |")
    if "scratch" in means:
        for m in methods:
            if m != "scratch":
                print(
                    f"scratch / {m}: {means['scratch'] / means[m]:.2f}x (means; censored runs at their bound)"
                )
    (args.out / "summary.json").write_text(json.dumps(rows, indent=2, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
