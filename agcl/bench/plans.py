"""The plans and the job list of a benchmark: one plan per AGCL variant from each task's `.agcl` file, one job
per (task, method, seed).

Plans are compiled through the compiler's API, in this process, exactly as `agclc compile` compiles them:
the file is checked (`agcl_dsl.frontend`); the experiment's `[dqn]` options are applied as `--set KEY=VALUE`
items (`agcl_dsl.overrides.with_overrides`: read as the file's `training { }` would read them, so the
compiler checks them); the variant sets the curriculum's fields as `--kind` / `--jump` do; and
`solver.compile.compile_model` compiles the model with the command's defaults (seed 0): the same plan, byte
for byte. Variants: agcl-graph → kind graph, agcl-sequence → kind sequence, agcl-paper → jump paper (kind as
written); every other method (scratch and the baselines) runs on the plan as written. So every plan of a task
carries the same env id, env settings and DQN options, and the plan file under DIR/plans/ is exactly what
ran. With `noise_seed = "per-run"` run seed s compiles with noise seed s (`--noise-seed s`), so each seed sees
another noise draw (one plan per variant and seed). A file the compiler refuses is a `PlanCheckError` with its
diagnostics.

A plan records its source file relative to the experiment file (`source_path`, POSIX form, e.g.
"../pogo_stick.agcl": the file is checked under that name, as `agclc compile` run in the experiment file's
folder names it), never the absolute path the checkout happens to sit at: a plan's sha256 is the resume key
of its runs, so the same experiment in a checkout moved or cloned elsewhere resumes the same runs. The key
leaves out the plan's `solver` report (which backend proved the optimum, how long it took): a compiler that
finds the same curriculum another way keeps the runs made on it (`training_key`).

agcl-auto → kind auto: none, sequence or graph, with or without shaping, as its plan's `auto` records
(its plan file is DIR/plans/<task>/auto-<jump>.json).

Jobs are listed seed-major (every task and method of seed 0 first), so a benchmark stopped part-way has the
same seeds for all methods.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

from agcl.bench.experiment import BenchTask, Experiment
from agcl_dsl.diagnostics import UserError
from agcl_dsl.plan import Plan

# the curriculum fields a variant sets, as `agclc compile --kind K` / `--jump J` set them
Variant = tuple[tuple[str, str], ...]

VARIANTS: dict[str, Variant] = {  # method → the curriculum fields that make its variant
    "agcl-graph": (("kind", "graph"),),
    "agcl-sequence": (("kind", "sequence"),),
    "agcl-paper": (("jump", "paper"),),
    "agcl-auto": (("kind", "auto"),),  # `curriculum auto`: the strategy the cost model predicts cheapest
}


@dataclass(frozen=True, slots=True)
class CompiledPlan:
    path: Path  # relative to the benchmark directory
    text: str  # canonical plan JSON (agcl_dsl.plan.plan_text)
    sha256: str  # the resume key: `training_key(text)`


@dataclass(frozen=True, slots=True)
class Job:
    """One run: what the runner passes to the method, and where it writes."""

    task: str
    method: str
    seed: int
    budget: int
    plan: CompiledPlan
    noise_seed: int | None  # the model's noise seed this run's plan was compiled with; None: no noise

    @property
    def key(self) -> tuple[str, str, int]:
        return (self.task, self.method, self.seed)

    @property
    def run_dir(self) -> Path:  # relative to the benchmark directory
        return Path("runs") / self.task / self.method / f"seed-{self.seed}"


class PlanCheckError(Exception):
    """A task file that does not compile, or whose plan cannot be run (wraps the underlying message)."""


def source_path(task: BenchTask, experiment: Experiment) -> str:
    """The task file as its plans record it: relative to the experiment file's folder, in POSIX form."""
    base = Path(experiment.path).resolve().parent
    return Path(os.path.relpath(Path(task.file).resolve(), base)).as_posix()


def build_jobs(
    experiment: Experiment,
    tasks: tuple[BenchTask, ...],
    methods: tuple[str, ...],
    seeds: int,
    budget: int | None,
) -> list[Job]:
    """Compiles and checks every plan the jobs need (nothing is written); raises PlanCheckError."""
    from agcl_dsl.diagnostics import AgclError
    from agcl_dsl.frontend import load_model

    file_noise: dict[str, int | None] = {}
    for task in tasks:
        try:
            model = load_model(task.file)
        except AgclError as exc:
            raise PlanCheckError(f"{task.file}: {exc}") from exc
        file_noise[task.name] = None if model.noise is None else model.noise.seed
    per_run = experiment.noise_seed == "per-run"
    requests: dict[tuple[str, Variant, int | None], BenchTask] = {}
    listed = []
    for seed in range(seeds):
        for task in tasks:
            if per_run and file_noise[task.name] is None:
                raise PlanCheckError(f'{task.file}: `noise_seed = "per-run"` needs a `noise` declaration')
            noise_seed = seed if per_run else file_noise[task.name]
            for method in methods:
                key = (task.name, VARIANTS.get(method, ()), seed if per_run else None)
                requests.setdefault(key, task)
                listed.append((task, method, seed, noise_seed, key))
    plans = {key: _compile(task, experiment, *key[1:]) for key, task in requests.items()}
    return [
        Job(task.name, method, seed, budget or task.budget, plans[key], noise_seed)
        for task, method, seed, noise_seed, key in listed
    ]


def _compile(
    task: BenchTask, experiment: Experiment, variant: Variant, noise_seed: int | None
) -> CompiledPlan:
    """One variant's plan, as `agclc compile SOURCE --emit json [--kind K] [--jump J] --set ...
    [--noise-seed N]` run in the experiment file's folder makes it (seed 0, the command's defaults)."""
    from agcl_dsl.plan import plan_from_json, plan_text

    try:
        plan = _compiled_plan(task, experiment, variant, noise_seed)
    except UserError as exc:  # the file's, the `[dqn]` options' or the search's; a bug propagates
        raise PlanCheckError(f"{task.file}: does not compile:\n{exc.render()}") from exc
    text = plan_text(plan)
    plan = plan_from_json(json.loads(text))  # checked as the runs will read it from DIR/plans/
    check_runnable(plan, task.file)
    kind = "auto" if plan.auto is not None else plan.curriculum.kind  # an auto plan is never another's file
    name = f"{kind}-{plan.curriculum.jump}"
    if noise_seed is not None:
        name += f"-noise-{noise_seed}"
    return CompiledPlan(Path("plans") / task.name / f"{name}.json", text, training_key(text))


def _compiled_plan(task: BenchTask, experiment: Experiment, variant: Variant, noise_seed: int | None) -> Plan:
    """The compiler's plan of the task file under its recorded name (`source_path`); raises UserError."""
    from agcl_dsl.diagnostics import AgclError, Diagnostic
    from agcl_dsl.frontend import check_bytes
    from agcl_dsl.overrides import with_noise_seed, with_overrides
    from solver.compile import compile_model

    source = source_path(task, experiment)
    try:
        data = (Path(experiment.path).resolve().parent / source).read_bytes()
    except OSError as exc:
        unreadable = Diagnostic("E008", "error", f"cannot read {source}: {exc.strerror}", None)
        raise AgclError([unreadable]) from None
    checked = check_bytes(data, source)
    if checked.model is None:
        raise AgclError(checked.errors)
    model = with_overrides(checked.model, [f"{key}={_setting_text(value)}" for key, value in experiment.dqn])
    if noise_seed is not None:
        model = with_noise_seed(model, noise_seed)
    if variant:
        model = dataclasses.replace(model, curriculum=dataclasses.replace(model.curriculum, **dict(variant)))
    return compile_model(model).plan


def _setting_text(value: object) -> str:
    """An experiment's `[dqn]` value as the language writes it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    return repr(value)


def training_key(text: str) -> str:
    """sha256 of a plan's canonical JSON without its `solver` report: everything a run reads, and nothing
    about how the curriculum was found."""
    data = json.loads(text)
    data.pop("solver", None)
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def check_runnable(plan: Plan, source: Path) -> None:
    """What `agcl run` checks before it writes anything: DQN options, the curriculum, every task's env."""
    from runtime.dqn import DQNConfig
    from runtime.schedule import stages, task_specs
    from runtime.train import make_product_env

    try:
        DQNConfig.from_options(dict(plan.training.options))
        specs = task_specs(plan)
        for stage in stages(plan):
            for vid in stage:
                make_product_env(specs[vid], 1, 0)
    except UserError as exc:  # an unknown env or setting, a bad option, a cyclic curriculum; a bug propagates
        raise PlanCheckError(f"{source}: {exc}") from exc
