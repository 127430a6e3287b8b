"""The plans and the job list of a benchmark: one plan per AGCL variant from each task's `.agcl` file, one job
per (task, method, seed).

Plans are compiled by the compiler's own command, `agclc compile` (`python -m solver.cli compile`, in a child
process, as a user would run it): the runtime never imports the solver. Variants: agcl-graph → `--kind
graph`, agcl-sequence → `--kind sequence`, agcl-paper → `--jump paper` (kind as written); every other method
(scratch and the baselines) runs on the plan as written. The experiment's `[dqn]` options are passed as
`--set KEY=VALUE` (read as the file's `training { }` would read them, so the compiler checks them), so every
plan of a task carries the same env id, env settings and DQN options, and the plan file under DIR/plans/ is
exactly what ran. With `noise_seed = "per-run"` run seed s compiles with `--noise-seed s`, so each seed sees
another noise draw (one plan per variant and seed). The distinct compiles of a job list run in parallel.

A plan records its source file relative to the experiment file (`source_path`, POSIX form, e.g.
"../pogo_stick.agcl"; the compiler runs in the experiment file's folder on that relative path), never the
absolute path the checkout happens to sit at: a plan's sha256 is the resume key of its runs, so the same
experiment in a checkout moved or cloned elsewhere resumes the same runs. The key leaves out the plan's
`solver` report (which backend proved the optimum, how long it took): a compiler that finds the same
curriculum another way keeps the runs made on it (`training_key`).

agcl-auto → `--kind auto`: none, sequence or graph, with or without shaping, as its plan's `auto` records
(its plan file is DIR/plans/<task>/auto-<jump>.json).

Jobs are listed seed-major (every task and method of seed 0 first), so a benchmark stopped part-way has the
same seeds for all methods.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from agcl_dsl.diagnostics import UserError
from runtime.bench.experiment import BenchTask, Experiment

VARIANTS: dict[str, tuple[str, ...]] = {  # method → the `agclc compile` flags that make its variant
    "agcl-graph": ("--kind", "graph"),
    "agcl-sequence": ("--kind", "sequence"),
    "agcl-paper": ("--jump", "paper"),
    "agcl-auto": ("--kind", "auto"),  # `curriculum auto`: the strategy the cost model predicts cheapest
}
COMPILER = (sys.executable, "-m", "solver.cli", "compile")  # `agclc compile`, with this interpreter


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
    requests: dict[tuple[str, tuple[str, ...], int | None], BenchTask] = {}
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
    with ThreadPoolExecutor(max_workers=max(1, min(len(requests), os.cpu_count() or 1))) as pool:
        futures = {key: pool.submit(_compile, task, experiment, *key[1:]) for key, task in requests.items()}
        plans = {key: future.result() for key, future in futures.items()}
    return [
        Job(task.name, method, seed, budget or task.budget, plans[key], noise_seed)
        for task, method, seed, noise_seed, key in listed
    ]


def _compile(
    task: BenchTask, experiment: Experiment, variant: tuple[str, ...], noise_seed: int | None
) -> CompiledPlan:
    """One variant's plan from `agclc compile` (seed 0), run in the experiment file's folder."""
    from agcl_dsl.plan import plan_from_json, plan_text

    argv = [*COMPILER, source_path(task, experiment), "--emit", "json", *variant]
    argv += [f"--set={key}={_setting_text(value)}" for key, value in experiment.dqn]
    if noise_seed is not None:
        argv += ["--noise-seed", str(noise_seed)]
    done = subprocess.run(
        argv, cwd=Path(experiment.path).resolve().parent, capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        raise PlanCheckError(f"{task.file}: `agclc compile` exit {done.returncode}:\n{done.stderr.strip()}")
    plan = plan_from_json(json.loads(done.stdout))  # a bad plan from the compiler is a bug: it propagates
    check_runnable(plan, task.file)
    kind = "auto" if plan.auto is not None else plan.curriculum.kind  # an auto plan is never another's file
    name = f"{kind}-{plan.curriculum.jump}"
    if noise_seed is not None:
        name += f"-noise-{noise_seed}"
    text = plan_text(plan)
    return CompiledPlan(Path("plans") / task.name / f"{name}.json", text, training_key(text))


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
