"""`agcl bench`: the subcommand's arguments and handler, added to the `agcl` command by `agcl.cli`.

    agcl bench EXPERIMENT [--seeds N] [--budget N] [--methods a,b] [--tasks a,b] [--workers N]
                          [--batch-seeds K] [--executor local|ray] [--out DIR] [--set OPTION=VALUE ...]

Everything is checked (`agcl.bench.runner.prepare`, a `BenchError` is a `UserError`: exit 2) before anything
is written; the runs then train with a progress display, and the table and the comparisons are printed. A
method that raises is a bug (exit 70); a bench that stops part-way (a worker died, a write failed, Ctrl-C)
exits 75, and rerunning it with the same DIR skips the finished runs. The exit codes are
`agcl_dsl.clitools`'s, shared with `agcl run` and `agclc`.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from agcl_dsl.clitools import EXIT_INTERNAL, EXIT_OK, Interrupted, UsageError
from runtime.cli import require_optional


def add_command(sub: Any) -> None:
    """Adds `bench` to the subparsers `sub` of the `agcl` command: its arguments, its handler (`run`) and how
    to continue after Ctrl-C (`how_to_continue`)."""
    bench = sub.add_parser(
        "bench", help="run an experiment's methods over seeds and write a comparison (agcl/bench/)"
    )
    bench.add_argument("experiment", help="a name in examples/experiments/ or a path to a .toml file")
    bench.add_argument("--seeds", type=int, help="run seeds 0..N-1 (default: the experiment's)")
    bench.add_argument("--budget", type=int, help="interactions per run (default: each task's)")
    bench.add_argument("--methods", help="comma-separated subset of the experiment's methods")
    bench.add_argument("--tasks", help="comma-separated subset of the experiment's tasks")
    bench.add_argument("--workers", type=int, default=2, help="runs in parallel (default 2)")
    bench.add_argument(
        "--batch-seeds",
        type=int,
        default=1,
        metavar="K",
        help="train up to K seeds of a single-task method (scratch, gsrs) in one worker, their updates "
        "batched: the same numbers, less CPU (runtime.lockstep); curricula and the other baselines run "
        "each seed alone (default 1: every seed alone)",
    )
    bench.add_argument("--executor", choices=("local", "ray"), default="local")
    bench.add_argument("--out", type=Path, help="output directory (default runs/bench/EXPERIMENT)")
    bench.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="OPTION=VALUE",
        help="a DQN option (runtime.dqn.DQNConfig) for every method, over the experiment's [dqn]",
    )
    bench.set_defaults(run=_bench, how_to_continue=_how_to_continue)


def _names(text: str | None) -> tuple[str, ...] | None:
    return None if text is None else tuple(n.strip() for n in text.split(",") if n.strip())


def _option(item: str) -> tuple[str, Any]:
    """OPTION=VALUE with VALUE read as a boolean, integer or float when it is one, else kept as text."""
    key, sep, text = item.partition("=")
    if not sep or not key.strip():
        raise UsageError(f"--set needs OPTION=VALUE, not {item!r}")
    value: Any = text.strip()
    if value.lower() in ("true", "false"):
        value = value.lower() == "true"
    else:
        for kind in (int, float):
            try:
                value = kind(value)
                break
            except ValueError:
                continue
    return key.strip(), value


def _bench(args: argparse.Namespace) -> int:
    from agcl.bench import runner

    require_optional(args.executor, tensorboard=False)
    opts = runner.BenchOptions(
        experiment=args.experiment,
        seeds=args.seeds,
        budget=args.budget,
        methods=_names(args.methods),
        tasks=_names(args.tasks),
        workers=args.workers,
        executor=args.executor,
        out=args.out,
        dqn=tuple(_option(item) for item in args.set),
        batch_seeds=args.batch_seeds,
    )
    prep = runner.prepare(opts)  # a BenchError is a UserError: exit 2

    from rich.console import Console

    from agcl.bench.display import bench_display
    from runtime.workers import RunInterrupted

    console = Console(stderr=True)
    again = f"rerun `agcl bench {args.experiment} --out {prep.out_dir}` with the same options to continue"
    start = time.perf_counter()

    def on_error(job: Any, trace: str) -> None:
        shown = trace if args.debug else trace.strip().splitlines()[-1] + " (traceback: `agcl --debug ...`)"
        console.print(f"[red]run {job.task}/{job.method}/seed-{job.seed} failed:[/red]\n{shown}", markup=True)

    try:
        with bench_display(console, {j.key: j.budget for j in prep.jobs}) as display:
            runs, trained = runner.execute_bench(
                prep, opts.workers, opts.executor, display, on_error, opts.batch_seeds
            )
        table, _ = runner.report(prep, runs)
    except runner.JobsFailed as exc:
        print(f"agcl: internal error: {exc}; a method raised (a bug), see above", file=sys.stderr)
        return EXIT_INTERNAL
    except RunInterrupted as exc:
        raise Interrupted(f"{exc}; {again}") from exc
    except OSError as exc:
        raise Interrupted(f"cannot write to {prep.out_dir}: {exc}; {again}") from exc
    print(table, end="")  # the comparison lines (log-rank first) are part of it
    skipped = len(prep.jobs) - trained
    print(
        f"{len(prep.jobs)} runs ({trained} trained now, {skipped} found finished) in "
        f"{time.perf_counter() - start:.1f} s"
    )
    out = prep.out_dir
    print(
        f"results: {out / 'results.json'}  table: {out / 'table.md'}  plots: {out / 'curves.png'}, "
        f"{out / 'survival.png'}"
    )
    return EXIT_OK


def _how_to_continue(args: argparse.Namespace) -> str:
    return "rerun the same command to continue (finished runs are kept)"
