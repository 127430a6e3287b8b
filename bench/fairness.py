"""Fairness controls: the graph curriculum with the stacked Σβ·Q target, with the distilled base-width target,
distilled with ε starting at 1.0 as for scratch, and learning from scratch, side by side on the same seeds.

    .venv/bin/python bench/fairness.py [--plan /tmp/ex/plan.json] [--seeds 3] [--first-seed 0]
                                       [--budget 200000] [--workers 2] [--variants stacked,distilled,...]
                                       [--out /tmp/fairness]

The plan is `examples/pogo_stick.agcl` compiled as written (`agclc compile examples/pogo_stick.agcl -o
plan.json`; compiled here when --plan is not given). Variants (DQN options over the plan's own):

- stacked:        distill_before_training=false (tasks train their sources' Σβ·Q as is: 128 or 192 units)
- distilled:      the defaults (every Σβ·Q wider than the base width is distilled to it before training)
- distilled-eps1: the defaults and eps_start_transfer=1.0 (transferred tasks explore like scratch)
- distilled-keep: the defaults and drop_failed_sources=false (a source that missed its threshold is still
                  transferred)
- distilled-eps1-keep: as distilled-eps1, and drop_failed_sources=false (failed sources still transferred:
                  isolates the ε start from the dropping of a source that missed its threshold)
- old:            distill_before_training=false, drop_failed_sources=false, plateau_stop=false (the defaults
                  before the fairness controls)
- scratch:        the target alone

All but the two -keep variants run by default.

Every run is the executor's, single-process and deterministic in its seed; runs go to a spawn process pool
of --workers. Interactions to threshold count the source tasks; "target" is the target's own interactions
until its threshold held (all it spent when censored, marked *); wall time is the run's, distillation
included (its seconds shown apart; it uses no env interactions).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import hashlib
import json
import multiprocessing
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agcl_dsl.plan import dump_plan, load_plan  # noqa: E402
from runtime.dqn import DQNConfig  # noqa: E402
from runtime.executor import RunSettings, execute  # noqa: E402
from runtime.results import build_results, write_all  # noqa: E402
from runtime.results_model import RunInfo  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
VARIANTS: dict[str, dict[str, object]] = {
    "stacked": {"distill_before_training": False},
    "distilled": {},
    "distilled-eps1": {"eps_start_transfer": 1.0},
    "distilled-keep": {"drop_failed_sources": False},
    "distilled-eps1-keep": {"eps_start_transfer": 1.0, "drop_failed_sources": False},
    "old": {"distill_before_training": False, "drop_failed_sources": False, "plateau_stop": False},
    "scratch": {},
}
DEFAULT_VARIANTS = ("stacked", "distilled", "distilled-eps1", "old", "scratch")


def one_run(plan_path: Path, variant: str, seed: int, budget: int, out_dir: Path) -> dict:
    plan = load_plan(plan_path)
    config = DQNConfig.from_options({**dict(plan.training.options), **VARIANTS[variant]})
    settings = RunSettings(budget=budget, seed=seed, scratch=variant == "scratch", workers=1)
    start = time.perf_counter()
    outcome = execute(plan, out_dir, settings, config)
    wall = time.perf_counter() - start
    run = RunInfo(seed=seed, budget=budget, scratch=settings.scratch, executor="local", workers=1, resumed=())
    sha = hashlib.sha256(plan_path.read_bytes()).hexdigest()
    results = build_results(plan, sha, outcome.order, outcome.outcomes, run, config, wall, outcome.repairs)
    write_all(out_dir, results, outcome.order, outcome.outcomes)
    target_task = next(t for t in results.tasks if t.is_target)
    spent = target_task.threshold_interactions
    return {
        "variant": variant,
        "seed": seed,
        "censored": results.target.censored,
        "time_to_threshold": results.target.time_to_threshold,
        "target": spent if spent is not None else target_task.interactions,
        "curriculum": results.curriculum_interactions,
        "wall_time_s": wall,
        "distill_s": sum(t.distill_wall_time_s for t in results.tasks),
        "target_init": target_task.init,
        "dropped": sorted(t.vertex_id for t in results.tasks if t.handoff == "dropped"),
        "plateaued": sorted(t.vertex_id for t in results.tasks if t.stop_reason == "plateau"),
    }


def fmt(values: list[float]) -> str:
    std = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{statistics.fmean(values):,.0f} ± {std:,.0f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plan", type=Path, help="a compiled pogo-stick plan (default: compile the example)")
    parser.add_argument("--seeds", type=int, default=3, help="how many seeds")
    parser.add_argument(
        "--first-seed", type=int, default=0, help="seeds first-seed .. first-seed + seeds - 1"
    )
    parser.add_argument("--budget", type=int, default=200_000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--variants", default=",".join(DEFAULT_VARIANTS), help=f"of {', '.join(VARIANTS)}")
    parser.add_argument("--out", type=Path, default=Path("/tmp/fairness"))
    args = parser.parse_args(argv)
    variants = [v for v in args.variants.split(",") if v]
    unknown = sorted(set(variants) - set(VARIANTS))
    if unknown:
        parser.error(f"unknown variant(s) {unknown}; known: {', '.join(VARIANTS)}")
    args.out.mkdir(parents=True, exist_ok=True)
    plan_path = args.plan
    if plan_path is None:
        from solver.compile import compile_path

        plan_path = args.out / "plan.json"
        dump_plan(compile_path(ROOT / "examples" / "pogo_stick.agcl", seed=0), plan_path)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    jobs = [(v, s) for s in seeds for v in variants]
    rows = []
    start = time.perf_counter()
    with cf.ProcessPoolExecutor(
        max_workers=args.workers, mp_context=multiprocessing.get_context("spawn")
    ) as pool:
        futures = [pool.submit(one_run, plan_path, v, s, args.budget, args.out / f"{v}-{s}") for v, s in jobs]
        for fut in cf.as_completed(futures):
            row = fut.result()
            rows.append(row)
            print(
                f"  {row['variant']:>19} seed {row['seed']}: {row['time_to_threshold']:,}"
                f"{'*' if row['censored'] else ''} (curriculum {row['curriculum']:,}, "
                f"target {row['target']:,}, {row['wall_time_s']:.1f} s, distil {row['distill_s']:.1f} s, "
                f"target init {row['target_init']}, dropped {row['dropped'] or '-'}, "
                f"plateaued {row['plateaued'] or '-'})",
                flush=True,
            )
    threshold = load_plan(plan_path).training.threshold
    print(
        f"\n{plan_path}: interactions to {threshold.metric} >= {threshold.value} over the last "
        f"{threshold.window} episodes (sources included), budget {args.budget:,}, "
        f"seeds {seeds[0]}..{seeds[-1]}, {args.workers} workers, "
        f"{time.perf_counter() - start:.0f} s in all (* = censored)"
    )
    print(
        "| variant | reached | to threshold, mean ± std | per seed | target, mean ± std | per seed "
        "| wall s (distil s), mean |\n|---|---|---|---|---|---|---|"
    )
    for v in variants:
        mine = sorted((r for r in rows if r["variant"] == v), key=lambda r: r["seed"])
        star = ["*" if r["censored"] else "" for r in mine]
        total = [r["time_to_threshold"] for r in mine]
        target = [r["target"] for r in mine]
        print(
            f"| {v} | {sum(not r['censored'] for r in mine)}/{len(mine)} | {fmt(total)} "
            f"| {', '.join(f'{x:,}{m}' for x, m in zip(total, star, strict=True))} | {fmt(target)} "
            f"| {', '.join(f'{x:,}{m}' for x, m in zip(target, star, strict=True))} "
            f"| {statistics.fmean(r['wall_time_s'] for r in mine):.1f} "
            f"({statistics.fmean(r['distill_s'] for r in mine):.1f}) |"
        )
    (args.out / "summary.json").write_text(json.dumps(rows, indent=2, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
