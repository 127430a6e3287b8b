"""`agclc` with the solver's `compile` subcommand added to the front end's commands (`agcl_dsl.cli`).

    agclc compile task.agcl -o plan.json [--emit dot|svg|json] [--explain] [--seed N]
                  [--backend cvxpy|highs] [--time] [--kind auto|graph|sequence] [--jump paper|smooth]
                  [--continuous sample|exact] [--value-limit N] [--cut-limit N] [--time-limit S]
                  [--set KEY=VALUE ...] [--noise-seed N] [--cost-model FILE]
    agclc calibrate RUN_DIR... [-o cost_model.json]
The plan is written atomically (the umask's mode) and only after the search succeeded. Standard output
carries `--emit`'s drawing (or the plan's JSON) and nothing else; `--explain`'s account (`solver.explain`),
warnings and the summary line go to standard error, so `agclc compile t.agcl --emit dot --explain | dot -Tsvg`
works. User mistakes exit 2 with a diagnostic and write nothing; `--emit svg` without Graphviz is refused
before the search when there is no `-o`, and after writing the plan when there is (exit 2 all the same).
`calibrate` fits the total-cost model (`solver.total_cost`) to the runs of `agcl bench` / `agcl run` folders
(`solver.calibrate`), prints the fit on stdout and writes the model with `-o`; `compile --cost-model FILE`
predicts with it instead of the shipped one (solver/data/cost_model.json).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from agcl_dsl.cli import Command
from agcl_dsl.cli import main as agclc_main
from agcl_dsl.clitools import EXIT_OK, EXIT_USER, MissingDependency
from agcl_dsl.diagnostics import AgclError, Diagnostic, render_all
from agcl_dsl.model import CURRICULUM_KINDS
from solver.buildability import CUT_LIMIT
from solver.instance import VALUE_LIMIT
from solver.milp import BACKENDS, DEFAULT_BACKEND, TIME_LIMIT
from solver.similarity import JUMPS


def _arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", type=Path, help="the .agcl file")
    p.add_argument("-o", "--output", type=Path, help="where to write plan.json (folders are created)")
    p.add_argument(
        "--emit",
        choices=("dot", "svg", "json"),
        help="print the DFA and curriculum (dot/svg) or the plan to stdout",
    )
    p.add_argument("--explain", action="store_true", help="print how the curriculum was chosen (to stderr)")
    p.add_argument("--seed", type=int, default=0, help="seed of sampling, noise and subsets (default 0)")
    p.add_argument(
        "--backend",
        choices=BACKENDS,
        default=DEFAULT_BACKEND,
        help=f"MILP/LP backend (default {DEFAULT_BACKEND})",
    )
    p.add_argument("--time", action="store_true", help="record the search's wall time in the plan")
    p.add_argument("--kind", choices=CURRICULUM_KINDS, help="override the file's curriculum kind")
    p.add_argument("--jump", choices=sorted(JUMPS), help="override the file's jump score")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a training setting or option over the file's, written as in `training { }` (repeatable)",
    )
    p.add_argument("--noise-seed", type=int, metavar="N", help="override the seed of the file's noise draw")
    p.add_argument(
        "--continuous",
        choices=("sample", "exact"),
        default="sample",
        help="real parameters: samples_per_node seeded values (default) or exact optimisation",
    )
    p.add_argument(
        "--value-limit",
        type=_positive,
        default=VALUE_LIMIT,
        metavar="N",
        help=f"values listed per task parameter; wider integer ranges are solved as intervals (default"
        f" {VALUE_LIMIT})",
    )
    p.add_argument(
        "--cut-limit",
        type=_positive,
        default=CUT_LIMIT,
        metavar="N",
        help=f"chosen tasks the environment cannot build excluded before E103 (default {CUT_LIMIT})",
    )
    p.add_argument(
        "--time-limit",
        type=_seconds,
        default=TIME_LIMIT,
        metavar="S",
        help=f"seconds the search's MILP/LP solves may take in all before E107 (default {TIME_LIMIT:g})",
    )
    p.add_argument(
        "--cost-model",
        type=Path,
        metavar="FILE",
        help="the total-cost model to predict with (`agclc calibrate -o FILE`; default: the shipped one)",
    )


def _seconds(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not x > 0 or x == float("inf"):
        raise argparse.ArgumentTypeError(f"{text} is not a positive, finite number of seconds")
    return x


def _positive(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"{n} is not at least 1")
    return n


def _run(args: argparse.Namespace) -> int:
    from agcl_dsl.frontend import load_model
    from agcl_dsl.plan import dump_plan, plan_text
    from solver.compile import compile_model
    from solver.render import graphviz_program, plan_dot, plan_svg

    if args.emit == "svg" and args.output is None:
        graphviz_program()  # nothing would be kept of the search: refuse before it
    from agcl_dsl.overrides import with_noise_seed, with_overrides

    model = with_overrides(load_model(args.file, args.state_limit), args.set)
    if args.noise_seed is not None:
        model = with_noise_seed(model, args.noise_seed)
    cost_model = None
    if args.cost_model is not None:
        from solver.total_cost import load_model as load_cost_model

        cost_model = load_cost_model(args.cost_model)
    overrides = {k: v for k, v in (("kind", args.kind), ("jump", args.jump)) if v is not None}
    if overrides:
        model = dataclasses.replace(model, curriculum=dataclasses.replace(model.curriculum, **overrides))
    compiled = compile_model(
        model,
        args.seed,
        args.backend,
        args.time,
        args.continuous,
        args.value_limit,
        args.cut_limit,
        args.time_limit,
        cost_model=cost_model,
    )
    if compiled.warnings:
        print(render_all(compiled.warnings), file=sys.stderr)
    plan = compiled.plan
    if args.output is not None:
        try:
            args.output.parent.mkdir(parents=True, exist_ok=True)
            dump_plan(plan, args.output)
        except OSError as e:
            raise AgclError(
                [Diagnostic("E106", "error", f"cannot write {args.output}: {e.strerror}", None)]
            ) from None
    if args.explain:
        from solver.explain import explain

        sys.stderr.write(explain(compiled))
    emitted = None
    if args.emit == "dot":
        emitted = plan_dot(plan)
    elif args.emit == "svg":
        try:
            emitted = plan_svg(plan)
        except (
            MissingDependency
        ) as e:  # no Graphviz: the plan is written already, only the drawing is missing
            e.with_hints(f"the plan is written all the same: {args.output}")
            raise
    elif args.emit == "json":
        emitted = plan_text(plan)
    if emitted is not None:
        sys.stdout.write(emitted)
    n = len(plan.curriculum.vertices)
    summary = f"{plan.curriculum.kind} curriculum, {n} task{'s' * (n != 1)}"
    if args.output is not None and not args.explain:
        print(f"{args.output}: {summary}", file=sys.stderr)
    elif args.output is None and emitted is None and not args.explain:
        print(f"{summary}; nothing written (give -o plan.json)", file=sys.stderr)
    return EXIT_OK


COMPILE = Command("compile", "compute a task's curriculum and write plan.json", _arguments, _run)


def _calibrate_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "dirs", type=Path, nargs="+", metavar="RUN_DIR", help="`agcl bench --out` or `agcl run --out` folders"
    )
    p.add_argument("-o", "--output", type=Path, help="where to write the fitted model (folders are created)")


def _calibrate(args: argparse.Namespace) -> int:
    from solver.calibrate import calibrate, summary
    from solver.total_cost import model_text

    model, reading = calibrate(args.dirs)
    sys.stdout.write(summary(model, reading))
    if args.output is None:
        print("nothing written (give -o cost_model.json)", file=sys.stderr)
        return EXIT_OK
    from agcl_dsl.files import write_atomic

    try:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(args.output, model_text(model))
    except OSError as e:
        raise AgclError(
            [Diagnostic("E106", "error", f"cannot write {args.output}: {e.strerror}", None)]
        ) from None
    print(f"{args.output}: cost model of {len(reading.runs)} runs", file=sys.stderr)
    return EXIT_OK


CALIBRATE = Command(
    "calibrate",
    "fit the total-cost model to measured runs and write it",
    _calibrate_arguments,
    _calibrate,
    checks=False,
)


def main(argv: list[str] | None = None) -> int:
    return agclc_main(argv, extra_commands=(COMPILE, CALIBRATE))


__all__ = ["CALIBRATE", "COMPILE", "EXIT_USER", "main"]

if __name__ == "__main__":
    sys.exit(main())
