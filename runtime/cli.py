"""`agcl run` and `agcl render`: train DQN agents through a compiled plan; draw an episode of a trained task.

    agcl run plan.json --out DIR [--budget N] [--seed S] [--executor local|ray] [--ray-address A]
                                 [--workers N] [--resume DIR] [--scratch]
    agcl render plan.json --run DIR [--task ID] [--out IMAGE.gif|.png] [--seed S] [--max-steps N]
                          [--epsilon E] [--frames K]

`add_commands` adds both subcommands (their arguments and handlers) to the `agcl` command, which `agcl.cli`
assembles with `agcl bench` (agcl/bench/). Everything about the input is checked before anything is written: a
plan failing its schema, an unknown environment, a bad environment setting or training option, or a cyclic
curriculum is a `UserError` (each with its code and the plan's JSON path): one clear message, exit 2. A run
that stops part-way (a worker process died, a write failed, Ctrl-C) prints how to continue and exits 75;
`--resume DIR` then skips the finished tasks. Any other failure is a bug: exit 70, the traceback with `agcl
--debug`. The codes and their mapping are `agcl_dsl.clitools`'s, shared with `agclc`. `agcl render` draws one
greedy episode of a trained task of the run in DIR (its checkpoint, verified against DIR/run.json) as a GIF or
a PNG strip (`runtime.render`); a missing run, a task the plan or the run does not have, or a run of another
plan is a `UsageError` (exit 2).
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from agcl_dsl.clitools import (
    EXIT_OK,
    Interrupted,
    MissingDependency,
    UsageError,
    require_module,
)
from agcl_dsl.diagnostics import UserError
from runtime.manifest import MANIFEST, read_manifest, write_manifest


def add_commands(sub: Any) -> None:
    """Adds `run` and `render` to the subparsers `sub` of the `agcl` command (`agcl.cli`): each parser's
    defaults carry its handler (`run`) and, for `run`, how to continue after Ctrl-C (`how_to_continue`)."""
    run = sub.add_parser("run", help="run a plan's curriculum (or --scratch) and write results to DIR")
    run.add_argument("plan", type=Path, help="plan.json written by `agclc compile`")
    run.add_argument("--out", type=Path, help="output directory (default: the --resume directory)")
    run.add_argument(
        "--budget",
        type=int,
        help="total interactions, sources included (default: the plan's; with --resume: DIR's)",
    )
    run.add_argument("--seed", type=int, help="the run's seed (default 0; with --resume: DIR's)")
    run.add_argument("--executor", choices=("local", "ray"), default="local")
    run.add_argument("--ray-address", help="connect to this Ray cluster (with --executor ray)")
    run.add_argument("--workers", type=int, default=2, help="parallel tasks per stage (default 2)")
    run.add_argument("--resume", type=Path, metavar="DIR", help="continue the run in DIR")
    run.add_argument(
        "--scratch",
        action="store_true",
        default=None,
        help="learn the target alone (the baseline; with --resume: as DIR's run did)",
    )
    run.add_argument(
        "--tensorboard",
        action="store_true",
        help="also write TensorBoard event files to DIR/tensorboard (needs the tensorboard package)",
    )
    run.set_defaults(run=_run, how_to_continue=_how_to_continue)
    render = sub.add_parser(
        "render", help="draw one greedy episode of a trained task of a run (a GIF or a PNG strip)"
    )
    render.add_argument("plan", type=Path, help="the plan.json the run in DIR was made with")
    render.add_argument(
        "--run", dest="run_dir", type=Path, required=True, metavar="DIR", help="the run's directory"
    )
    render.add_argument("--task", help="the task (vertex id) to draw (default: the target)")
    render.add_argument(
        "--out", type=Path, help="IMAGE.gif (every step) or IMAGE.png (a strip); default DIR/render/TASK.gif"
    )
    render.add_argument("--seed", type=int, default=0, help="the episode's seed (default 0)")
    render.add_argument("--max-steps", type=int, help="stop the episode after N steps (default: its horizon)")
    render.add_argument("--frames", type=int, default=8, help="frames in a PNG strip (default 8)")
    render.add_argument(
        "--epsilon",
        type=float,
        default=0.0,
        help="act ε-greedily with this ε, as training does (default 0: greedy)",
    )
    render.set_defaults(run=_render)


class ResumeError(UsageError):
    """`--resume DIR` where DIR holds no run, or a run made with another plan, seed, budget or --scratch."""

    default_code = "E303"


def _how_to_continue(args: argparse.Namespace) -> str:
    out = args.resume if args.resume is not None else args.out
    return f"continue with `agcl run {args.plan} --resume {out}`"


def _prepare(args: argparse.Namespace) -> tuple[Any, ...]:
    """Loads and checks everything; raises UsageError before anything is written."""
    from agcl_dsl.plan import PlanError, load_plan
    from runtime.dqn import DQNConfig
    from runtime.executor import RunSettings
    from runtime.schedule import stages, task_specs
    from runtime.train import make_product_env

    if args.out is None and args.resume is None:
        raise UsageError("give --out DIR (or --resume DIR)", path="--out")
    if args.out is not None and args.resume is not None and args.out.resolve() != args.resume.resolve():
        raise UsageError("--out and --resume name different directories", path="--out")
    out_dir: Path = args.resume if args.resume is not None else args.out
    if out_dir.exists() and not out_dir.is_dir():
        raise UsageError(f"{out_dir} exists and is not a directory", path="--out")
    if args.budget is not None and args.budget < 1:
        raise UsageError("must be a positive number of interactions", path="--budget")
    if args.workers < 1:
        raise UsageError("must be at least 1", path="--workers")
    if args.ray_address and args.executor != "ray":
        raise UsageError("needs --executor ray", path="--ray-address")
    require_optional(args.executor, args.tensorboard)
    previous = _previous_run(out_dir) if args.resume is not None else {}
    try:
        raw = args.plan.read_bytes()
    except OSError as exc:
        raise PlanError(f"cannot read the plan ({exc.strerror})", "", code="E201").at(args.plan) from None
    # not given: the resumed run's value, else the default
    seed = _given(args.seed, previous.get("seed"), 0)
    scratch = _given(args.scratch, previous.get("scratch"), False)
    try:
        plan = load_plan(args.plan)
        _check_option_types(dict(plan.training.options))
        config = DQNConfig.from_options(dict(plan.training.options))
        order = stages(plan, scratch)
        specs = task_specs(plan)
        index = {v.id: i for i, v in enumerate(plan.curriculum.vertices)}
        for stage in order:
            for vid in stage:
                try:  # the env's own validation (world sizes, counts, settings) before anything trains
                    make_product_env(specs[vid], 1, 0)
                except UserError as exc:
                    where = f"$.curriculum.vertices[{index[vid]}].initial"
                    exc.with_hints(f"raised building the env of task {vid!r} ({where})")
                    raise
    except UserError as exc:  # the plan's: its schema, environment, options or curriculum
        exc.at(args.plan)
        if exc.code == "E202":  # not JSON: most likely the .agcl task itself
            exc.with_hints(_compile_first(args.plan))
        raise
    settings = RunSettings(
        budget=_given(args.budget, previous.get("budget"), plan.training.budget),
        seed=seed,
        scratch=scratch,
        executor=args.executor,
        workers=args.workers,
        ray_address=args.ray_address,
    )
    manifest = {
        "plan_sha256": hashlib.sha256(raw).hexdigest(),
        "seed": settings.seed,
        "budget": settings.budget,
        "scratch": settings.scratch,
    }
    diff = sorted(k for k in manifest if previous.get(k) != manifest[k])
    if args.resume is not None and diff:
        shown = ", ".join(
            f"{k} {previous.get(k)!r} (now {manifest[k]!r})" for k in diff if k != "plan_sha256"
        )
        raise ResumeError(
            "holds a run of another plan" if "plan_sha256" in diff else f"holds a run with {shown}",
            file=out_dir,
            hints=(
                f"resume with the plan it ran and without --seed, --budget or --scratch (they are read from"
                f" {out_dir / MANIFEST}), or give another --out DIR for a new run",
            ),
        )
    return plan, config, order, settings, manifest, out_dir


def _check_option_types(options: dict[str, Any]) -> None:
    """A plan's training options have their JSON types, with no coercion (`from_options` also reads text,
    which --set and TOML need): each value goes to `Option.check` as JSON gave it, so an integer option is a
    JSON integer (2.7 is not 2), a boolean one true or false (the text "false" is not), a real one a number;
    only `hidden` may be text ("64,64"), or a list of integers."""
    from agcl_dsl.learners import LEARNERS, OptionValueError
    from runtime.dqn import option_error

    learner = LEARNERS["dqn"]
    for key, value in options.items():
        option = learner.option(key)
        if option is None:  # unknown names are from_options' error
            continue
        try:
            option.check(option.parse(value) if option.kind == "widths" and isinstance(value, str) else value)
        except OptionValueError as exc:
            raise option_error(exc) from None


RAY_HINT = "install it with `pip install 'agcl[ray]'` (or `pip install ray`), or use --executor local"


def require_optional(executor: str, tensorboard: bool) -> None:
    """The optional packages the options need are importable, before anything runs or is written
    (MissingDependency, exit 2, otherwise)."""
    if executor == "ray":
        require_module("ray", "--executor ray", RAY_HINT)
    if tensorboard:
        from runtime import tensorboard as tb

        if not tb.available():
            raise MissingDependency(
                "needs the tensorboard package, which is not installed",
                path="--tensorboard",
                hints=(tb.INSTALL_HINT,),
            )


def _given(value: Any, resumed: Any, default: Any) -> Any:
    """The command line's value; when it gives none, the resumed run's, else the default."""
    if value is not None:
        return value
    return resumed if resumed is not None else default


def _previous_run(out_dir: Path) -> dict[str, Any]:
    """DIR/run.json of the run to resume: its plan hash, seed, budget and --scratch (`runtime.manifest`)."""
    previous = read_manifest(out_dir)
    fields = {"plan_sha256": str, "seed": int, "budget": int, "scratch": bool}
    if previous is None or any(not isinstance(previous.get(k), t) for k, t in fields.items()):
        raise ResumeError(
            f"no run to resume ({MANIFEST} missing or unreadable)",
            file=out_dir,
            hints=(f"start a new run there with `--out {out_dir}`",),
        )
    return previous


def _compile_first(path: Path) -> str:
    plan = path.with_suffix(".json") if path.suffix == ".agcl" else Path("plan.json")
    task = path if path.suffix == ".agcl" else Path("TASK.agcl")
    return (
        f"`agcl run` takes the plan a task compiles to: `agclc compile {task} -o {plan}`, then "
        f"`agcl run {plan} --out DIR`"
    )


def _run(args: argparse.Namespace) -> int:
    plan, config, order, settings, manifest, out_dir = _prepare(args)

    from rich.console import Console

    from runtime.checkpoints import CHECKPOINT_DIR
    from runtime.executor import execute
    from runtime.results import build_results, print_summary, summary_table, write_all
    from runtime.results_model import RunInfo
    from runtime.workers import RunInterrupted

    console = Console(stderr=True)
    start = time.perf_counter()
    try:
        if args.resume is None:  # a resume keeps DIR's manifest: the same run, its checkpoints' digests
            _clear_previous(out_dir, CHECKPOINT_DIR)
            write_manifest(out_dir, manifest)
        with _progress(console) as report:
            outcome = execute(
                plan,
                out_dir,
                settings,
                config,
                report.update,
                on_start=report.start,
                on_finish=report.finish,
                resume=args.resume is not None,
                on_warning=lambda text: console.print(f"agcl: warning: {text}", markup=False, soft_wrap=True),
            )
        run_info = RunInfo(
            seed=settings.seed,
            budget=settings.budget,
            scratch=settings.scratch,
            executor=settings.executor,
            workers=settings.workers,
            resumed=outcome.resumed,
        )
        results = build_results(
            plan,
            manifest["plan_sha256"],
            outcome.order,
            outcome.outcomes,
            run_info,
            config,
            time.perf_counter() - start,
            outcome.repairs,
        )
        write_all(out_dir, results, outcome.order, outcome.outcomes)
        if args.tensorboard:
            from runtime.tensorboard import write_tensorboard

            write_tensorboard(out_dir, results, outcome.outcomes)
    except RunInterrupted as exc:  # a TaskFailed (a bug in a task) goes on to the wrapper: exit 70
        raise Interrupted(f"{exc}; {_how_to_continue(args)}") from exc
    except OSError as exc:
        raise Interrupted(f"cannot write to {out_dir}: {exc}; {_how_to_continue(args)}") from exc
    print_summary(summary_table(results))
    print(f"results: {out_dir / 'results.json'}  plot: {out_dir / 'learning_curve.png'}")
    if args.tensorboard:
        print(f"tensorboard: tensorboard --logdir {out_dir / 'tensorboard'}")
    return EXIT_OK


def _render(args: argparse.Namespace) -> int:
    """`agcl render`: everything checked first (UsageError, exit 2), then the episode drawn and written."""
    from agcl_dsl.plan import PlanError, load_plan
    from runtime.manifest import recorded_digests

    run_dir: Path = args.run_dir
    if not run_dir.is_dir():
        raise UsageError(f"{run_dir} is not a run directory (it does not exist)", path="--run")
    for name, value, low in (("--max-steps", args.max_steps, 1), ("--frames", args.frames, 1)):
        if value is not None and value < low:
            raise UsageError(f"must be at least {low}", path=name)
    if not 0.0 <= args.epsilon <= 1.0:
        raise UsageError("must lie in [0, 1]", path="--epsilon")
    try:
        raw = args.plan.read_bytes()
    except OSError as exc:
        raise PlanError(f"cannot read the plan ({exc.strerror})", "", code="E201").at(args.plan) from None
    try:
        plan = load_plan(args.plan)
    except UserError as exc:
        raise exc.at(args.plan) from None
    manifest = read_manifest(run_dir) or {}
    made_with = manifest.get("plan_sha256")
    if isinstance(made_with, str) and made_with != hashlib.sha256(raw).hexdigest():
        raise UsageError(
            f"the run in {run_dir} was made with another plan",
            path="--run",
            hints=(f"give the plan that {run_dir / MANIFEST} names by its sha256",),
        )
    ids = [v.id for v in plan.curriculum.vertices]
    task = args.task if args.task is not None else next(v.id for v in plan.curriculum.vertices if v.is_target)
    if task not in ids:
        raise UsageError(f"the plan has no task {task!r} (its tasks: {', '.join(ids)})", path="--task")
    out: Path = args.out if args.out is not None else run_dir / "render" / f"{task}.gif"
    if out.suffix.lower() not in (".gif", ".png"):
        raise UsageError(f"{out.name}: the image must be a .gif or a .png", path="--out")

    from runtime.checkpoints import UnverifiedCheckpoint, checkpoint_path, load_checkpoint, verified_bytes
    from runtime.render import NotDrawable, greedy_frames, write_images
    from runtime.schedule import task_specs

    path = checkpoint_path(run_dir, task)
    if not path.is_file():
        done = [v for v in ids if checkpoint_path(run_dir, v).is_file()]
        raise UsageError(
            f"task {task!r} has no checkpoint in {run_dir} (not trained, or trained in another run)",
            path="--task",
            hints=(f"tasks with a checkpoint there: {', '.join(done) if done else 'none'}",),
        )
    try:
        outcome = load_checkpoint(path, verified_bytes(path, recorded_digests(run_dir).get(task)))
    except UnverifiedCheckpoint as exc:
        raise UsageError(f"checkpoint {path} {exc}", path="--run") from None
    try:
        spec = task_specs(plan)[task]
        episode = greedy_frames(spec, outcome.network, args.seed, args.max_steps, args.epsilon)
    except NotDrawable as exc:
        raise UsageError(str(exc), path="plan") from None
    try:
        write_images(episode.frames, out, strip=args.frames)
    except OSError as exc:
        raise UsageError(f"cannot write {out}: {exc.strerror or exc}", path="--out") from None
    res = outcome.result
    print(
        f"{out}: one {'greedy' if args.epsilon == 0 else f'ε-greedy (ε = {args.epsilon:g})'} episode of task "
        f"{task!r} (seed {args.seed}), {len(episode.frames)} frames: "
        f"{'reached its goal' if episode.success else 'did not reach its goal'} "
        f"in {_episode_length(episode)}; "
        f"the network after {res.interactions} interactions "
        f"({'threshold reached' if res.reached_threshold else 'threshold not reached'})"
    )
    return EXIT_OK


def _episode_length(episode: Any) -> str:
    """'57 steps', or '57 decisions (112 env steps)' under action repeat."""
    if episode.env_steps == episode.length:
        return f"{episode.length} steps"
    return f"{episode.length} decisions ({episode.env_steps} env steps)"


PREVIOUS_OUTPUTS = ("results.json", "curves.csv", "learning_curve.png")


def _clear_previous(out_dir: Path, checkpoint_dir: str) -> None:
    """A fresh run in a directory that held one: its old checkpoints must not be picked up, and its results
    must not stand beside the new run.json should this run stop before it writes its own."""
    for name in PREVIOUS_OUTPUTS:
        (out_dir / name).unlink(missing_ok=True)
    checkpoints = out_dir / checkpoint_dir
    if checkpoints.is_dir():
        for path in checkpoints.glob("*.pt"):
            path.unlink()


class _Bars:
    """rich progress: one bar per task, advanced from the workers' progress reports."""

    def __init__(self, progress: Any):
        self.progress = progress
        self.tasks: dict[str, Any] = {}

    def start(self, job: Any) -> None:
        total = max(1, job.budget)
        self.tasks[job.spec.vertex_id] = self.progress.add_task(job.spec.vertex_id, total=total, success=0.0)

    def update(self, vertex_id: str, interactions: int, success: float) -> None:
        if vertex_id in self.tasks:
            self.progress.update(self.tasks[vertex_id], completed=interactions, success=success)

    def finish(self, outcome: Any) -> None:
        res = outcome.result
        self.update(res.vertex_id, res.interactions, res.final_success)
        if res.vertex_id in self.tasks:
            self.progress.stop_task(self.tasks[res.vertex_id])


@contextlib.contextmanager
def _progress(console: Any) -> Iterator[_Bars]:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    columns = (
        TextColumn("{task.description:>12}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("success {task.fields[success]:.2f}"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=console) as progress:
        yield _Bars(progress)
