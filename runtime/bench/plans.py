"""The plans and the job list of a benchmark: one plan per AGCL variant from each task's `.agcl` file, one job
per (task, method, seed).

Variants: the file's checked model (`load_model`) with its curriculum kind or jump replaced
(`dataclasses.replace`) and compiled in process (`compile_model`, seed 0): agcl-graph → kind graph,
agcl-sequence → kind sequence, agcl-paper → jump paper (kind as written). Every other method (scratch and the
baselines) runs on the plan as written. The experiment's `[dqn]` options are merged into the model's training
options before compiling, so every plan of a task carries the same env id, env settings and DQN options, and
the plan file under DIR/plans/ is exactly what ran. With `noise_seed = "per-run"` run seed s compiles the
model with `noise.seed = s`, so each seed sees another noise draw (one plan per variant and seed).

A plan records its source file relative to the experiment file (`source_path`, POSIX form, e.g.
"../pogo_stick.agcl"), never the absolute path the checkout happens to sit at: a plan's sha256 is the resume
key of its runs, so the same experiment in a checkout moved or cloned elsewhere resumes the same runs. The
key leaves out the plan's `solver` report (which backend proved the optimum, how long it took): a compiler
that finds the same curriculum another way keeps the runs made on it (`training_key`).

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

from agcl_dsl.diagnostics import UserError
from agcl_dsl.model import Model
from runtime.bench.experiment import BenchTask, Experiment

VARIANTS: dict[str, dict[str, str]] = {  # method → the curriculum fields it replaces
    "agcl-graph": {"kind": "graph"},
    "agcl-sequence": {"kind": "sequence"},
    "agcl-paper": {"jump": "paper"},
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


def variant_model(model: Model, method: str, dqn: tuple[tuple[str, object], ...]) -> Model:
    """The model a method runs on: the curriculum as the variant says (as written for non-AGCL methods),
    the experiment's DQN options over the file's."""
    curriculum = dataclasses.replace(model.curriculum, **VARIANTS.get(method, {}))
    options = tuple(sorted({**dict(model.training.options), **dict(dqn)}.items()))
    training = dataclasses.replace(model.training, options=options)
    return dataclasses.replace(model, curriculum=curriculum, training=training)


def source_path(task: BenchTask, experiment: Experiment) -> str:
    """The task file as its plans record it: relative to the experiment file's folder, in POSIX form."""
    base = Path(experiment.path).resolve().parent
    return Path(os.path.relpath(Path(task.file).resolve(), base)).as_posix()


def with_noise_seed(model: Model, seed: int) -> Model:
    if model.noise is None:
        raise PlanCheckError(f'{model.source_file}: `noise_seed = "per-run"` needs a `noise` declaration')
    return dataclasses.replace(model, noise=dataclasses.replace(model.noise, seed=seed))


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

    cache: dict[tuple[str, str, str, int | None], CompiledPlan] = {}
    models: dict[str, Model] = {}
    for task in tasks:
        try:
            model = load_model(task.file)
        except AgclError as exc:
            raise PlanCheckError(f"{task.file}: {exc}") from exc
        models[task.name] = dataclasses.replace(model, source_file=source_path(task, experiment))
    jobs = []
    for seed in range(seeds):
        for task in tasks:
            model = models[task.name]
            noise_seed = None
            if experiment.noise_seed == "per-run":
                model, noise_seed = with_noise_seed(model, seed), seed
            elif model.noise is not None:
                noise_seed = model.noise.seed
            for method in methods:
                m = variant_model(model, method, experiment.dqn)
                key = (task.name, m.curriculum.kind, m.curriculum.jump, noise_seed)
                if key not in cache:
                    cache[key] = _compile(task, m, noise_seed if experiment.noise_seed == "per-run" else None)
                jobs.append(Job(task.name, method, seed, budget or task.budget, cache[key], noise_seed))
    return jobs


def _compile(task: BenchTask, model: Model, noise_seed: int | None) -> CompiledPlan:
    from agcl_dsl.diagnostics import AgclError
    from agcl_dsl.plan import plan_text
    from solver.compile import compile_model

    try:
        plan = compile_model(model, seed=0).plan
    except AgclError as exc:
        raise PlanCheckError(f"{task.file}: {exc}") from exc
    check_runnable(plan, task.file)
    name = f"{model.curriculum.kind}-{model.curriculum.jump}"
    if noise_seed is not None:
        name += f"-noise-{noise_seed}"
    text = plan_text(plan)
    return CompiledPlan(Path("plans") / task.name / f"{name}.json", text, training_key(text))


def training_key(text: str) -> str:
    """sha256 of a plan's canonical JSON without its `solver` report: everything a run reads, and nothing
    about how the curriculum was found."""
    data = json.loads(text)
    data.pop("solver", None)
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def check_runnable(plan, source: Path) -> None:
    """What `agcl run` checks before it writes anything: DQN options, the curriculum, every task's env."""
    from runtime.dqn import DQNConfig
    from runtime.executor import stages, task_specs
    from runtime.train import make_product_env

    try:
        DQNConfig.from_options(dict(plan.training.options))
        specs = task_specs(plan)
        for stage in stages(plan):
            for vid in stage:
                make_product_env(specs[vid], 1, 0)
    except UserError as exc:  # an unknown env or setting, a bad option, a cyclic curriculum; a bug propagates
        raise PlanCheckError(f"{source}: {exc}") from exc
