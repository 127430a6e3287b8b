"""An experiment of `agcl bench`, as data: `examples/experiments/<name>.toml`, read with stdlib tomllib.

    description = "The paper's gridworld: ..."
    task = "../pogo_stick.agcl"          # or tasks = ["a.agcl", {file = "b.agcl", budget = 500000}]
    methods = ["agcl-graph", "agcl-sequence", "scratch"]
    seeds = 10                           # run seeds 0..seeds-1 (default DEFAULT_SEEDS)
    budget = 300000                      # interactions per run; a task entry may give its own
    noise_seed = "per-run"               # optional: run seed s compiles the file with its noise seed set to s
    [dqn]                                # optional: DQN options for every method, over the file's own
    learning_starts = 300

Paths are relative to the toml file. A task's name (its folder under DIR/runs/) is its file's stem unless the
entry gives `name`. Nothing here knows which methods exist: the runner checks the names against
`runtime.baselines.METHODS`.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

EXPERIMENTS_DIR = Path(__file__).resolve().parents[2] / "examples" / "experiments"
NOISE_SEEDS = ("as-written", "per-run")
_KEYS = {"description", "task", "tasks", "methods", "seeds", "budget", "noise_seed", "dqn"}
_TASK_KEYS = {"file", "name", "budget"}
DEFAULT_SEEDS = 10  # enough for a Kaplan–Meier median with a CI and a log-rank test to say something


class ExperimentError(Exception):
    """An experiment that cannot be found or read, or that is not well formed."""


@dataclass(frozen=True, slots=True)
class BenchTask:
    name: str
    file: Path
    budget: int


@dataclass(frozen=True, slots=True)
class Experiment:
    name: str
    path: Path
    description: str
    tasks: tuple[BenchTask, ...]
    methods: tuple[str, ...]
    seeds: int
    noise_seed: str  # "as-written" | "per-run"
    dqn: tuple[tuple[str, Any], ...]  # DQN options over each file's own, sorted by name

    def task(self, name: str) -> BenchTask:
        return next(t for t in self.tasks if t.name == name)


def known_experiments() -> list[str]:
    return sorted(p.stem for p in EXPERIMENTS_DIR.glob("*.toml"))


def experiment_path(name: str) -> Path:
    """A name in examples/experiments/, or a path to a .toml file."""
    if name.endswith(".toml") or "/" in name:
        path = Path(name)
        if not path.is_file():
            raise ExperimentError(f"{name}: no such experiment file")
        return path
    path = EXPERIMENTS_DIR / f"{name}.toml"
    if not path.is_file():
        known = ", ".join(known_experiments()) or "none"
        raise ExperimentError(f"unknown experiment {name!r}; known: {known} (or give a path to a .toml file)")
    return path


def load_experiment(name: str) -> Experiment:
    path = experiment_path(name)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise ExperimentError(f"{path}: cannot read it ({exc})") from exc
    except tomllib.TOMLDecodeError as exc:
        raise ExperimentError(f"{path}: not valid TOML ({exc})") from exc
    try:
        return _experiment(path, data)
    except ExperimentError as exc:
        raise ExperimentError(f"{path}: {exc}") from None


def _experiment(path: Path, data: dict[str, Any]) -> Experiment:
    unknown = sorted(set(data) - _KEYS)
    if unknown:
        raise ExperimentError(f"unknown key(s) {unknown}; known: {sorted(_KEYS)}")
    if ("task" in data) == ("tasks" in data):
        raise ExperimentError("give exactly one of `task = FILE` and `tasks = [...]`")
    budget = _positive(data, "budget", None)
    entries = [data["task"]] if "task" in data else data["tasks"]
    if not isinstance(entries, list) or not entries:
        raise ExperimentError("`tasks` must be a non-empty list")
    tasks = tuple(_task(path.parent, entry, budget) for entry in entries)
    names = [t.name for t in tasks]
    if len(set(names)) != len(names):
        raise ExperimentError(f"two tasks share a name ({names}); give each a distinct `name`")
    methods = data.get("methods")
    if not isinstance(methods, list) or not methods or not all(isinstance(m, str) for m in methods):
        raise ExperimentError("`methods` must be a non-empty list of method names")
    if len(set(methods)) != len(methods):
        raise ExperimentError("`methods` lists a method twice")
    noise = data.get("noise_seed", "as-written")
    if noise not in NOISE_SEEDS:
        raise ExperimentError(f"`noise_seed` must be one of {list(NOISE_SEEDS)}, not {noise!r}")
    dqn = data.get("dqn", {})
    if not isinstance(dqn, dict):
        raise ExperimentError("`dqn` must be a table of DQN options")
    bad = sorted(k for k, v in dqn.items() if not isinstance(v, int | float | str | bool))
    if bad:
        raise ExperimentError(f'DQN option(s) {bad} must be a number, string or boolean (hidden = "64,64")')
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ExperimentError("`description` must be a string")
    return Experiment(
        name=path.stem,
        path=path,
        description=description,
        tasks=tasks,
        methods=tuple(methods),
        seeds=_positive(data, "seeds", DEFAULT_SEEDS),
        noise_seed=noise,
        dqn=tuple(sorted(dqn.items())),
    )


def _task(base: Path, entry: Any, budget: int | None) -> BenchTask:
    if isinstance(entry, str):
        entry = {"file": entry}
    if not isinstance(entry, dict) or "file" not in entry:
        raise ExperimentError("a task is a file name or a table with `file` (and optional `name`, `budget`)")
    unknown = sorted(set(entry) - _TASK_KEYS)
    if unknown:
        raise ExperimentError(f"unknown task key(s) {unknown}; known: {sorted(_TASK_KEYS)}")
    file = (base / entry["file"]).resolve()
    if not file.is_file():
        raise ExperimentError(f"task file {entry['file']!r} not found ({file})")
    own = _positive(entry, "budget", budget)
    if own is None:
        raise ExperimentError(f"no budget for task {entry['file']!r}: give `budget` (top level or per task)")
    name = entry.get("name", file.stem)
    if not isinstance(name, str) or not name or "/" in name or name.startswith("."):
        raise ExperimentError(f"bad task name {name!r}")
    return BenchTask(name, file, own)


def _positive(data: dict[str, Any], key: str, default: int | None) -> int | None:
    value = data.get(key, default)
    if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 1):
        raise ExperimentError(f"`{key}` must be a positive integer, not {value!r}")
    return value
