"""`agclc calibrate`: measured runs → the records `solver.total_cost` fits, the fit, and what it was
fitted on.

Reads, as plain JSON (the solver never imports the runtime):
- `agcl bench` folders: DIR/runs/<task>/<method>/seed-<s>/result.json (schema `agcl-bench-run/1`), each
  naming its plan under DIR (`plan`, checked against `plan_sha256`: the plan file's sha256 or its training
  key, the sha256 of its canonical JSON without `solver`). A seed folder without result.json (a run still
  going) is skipped and counted.
- `agcl run` folders: DIR/results.json (schema `agcl-results/1`); the plan is the .json file in DIR or its
  parent whose sha256 is the run's `plan.plan_sha256` (DIR/plan.json first).
What a run gives: `scratch` the target alone; `agcl-*` (and a run's non-scratch plan) each source's spent
interactions and the target's own (time to threshold less the sources'); any other method (GSRS, QRM, ...)
its time to threshold, as a ratio to scratch. Runs on environments the model has no features for are skipped
and counted. Mistakes (a folder with no runs, a file that is not a run, a missing plan, runs whose plans
train with different learner settings — `training` less its budgets and seed count — which one model cannot
describe) are E108, exit 2.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from agcl_dsl.diagnostics import UserError
from solver.total_cost import (
    CRAFTING_ID,
    PRIORS,
    CostModel,
    LogNormal,
    Record,
    Shape,
    fit,
    has_features,
    method_x,
    scratch_x,
    source_x,
    transfer_x,
)

BENCH_SCHEMA = "agcl-bench-run/1"
RESULTS_SCHEMA = "agcl-results/1"


class CalibrationError(UserError):
    """`agclc calibrate`'s input: a folder with no runs, a run file that is not one, a plan not found."""

    default_code = "E108"


@dataclass(frozen=True, slots=True)
class Run:
    """One measured run: its records and, for the checks, its shape and measured total."""

    task: str
    method: str
    source: str  # the file it was read from
    shape: Shape
    records: tuple[Record, ...]
    total: int  # time to threshold, sources included (a lower bound when not reached)
    reached: bool
    version: str | None
    commit: str | None
    learner: str | None = None  # the plan's learner settings (`learner_key`); None: the plan names none

    @classmethod
    def of(
        cls,
        task: str,
        method: str,
        path: Path,
        shape: Shape,
        records: tuple[Record, ...],
        total: int,
        reached: bool,
        platform: dict[str, Any],
        learner: str | None = None,
    ) -> Run:
        """A run read from `path`, with the agcl version and commit its `platform` record names."""
        versions = platform.get("versions") or {}
        return cls(
            task,
            method,
            str(path),
            shape,
            records,
            total,
            reached,
            versions.get("agcl"),
            platform.get("source_commit"),
            learner,
        )


@dataclass
class Reading:
    runs: list[Run] = field(default_factory=list)
    unfinished: int = 0  # bench seed folders without result.json
    skipped_env: Counter = field(default_factory=Counter)  # runs on environments without features


def _load_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as e:
        raise CalibrationError(f"cannot read it ({e})", file=path) from None
    except json.JSONDecodeError as e:
        raise CalibrationError(f"not JSON ({e})", file=path) from None


def training_key(text: str) -> str:
    """sha256 of a plan's canonical JSON without its `solver` report (the key `agcl bench` records)."""
    data = json.loads(text)
    data.pop("solver", None)
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


# `training` entries that change only when a run stops, not how fast it learns
NOT_LEARNER = ("budget", "source_budget", "seeds")


def learner_key(plan: Any) -> str | None:
    """The plan's learner settings as canonical JSON: its `training` section (algorithm, options,
    thresholds, shaping, ...) less `NOT_LEARNER`; None when the plan has no `training` section."""
    training = plan.get("training") if isinstance(plan, dict) else None
    if not isinstance(training, dict):
        return None
    kept = {k: v for k, v in training.items() if k not in NOT_LEARNER}
    return json.dumps(kept, sort_keys=True, separators=(",", ":"))


def _shape(path: Path, want: str | None, run_file: Path) -> tuple[Shape, str | None]:
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise CalibrationError(
            f"cannot read the plan it names, {path} ({e.strerror})", file=run_file
        ) from None
    if want is not None and want not in (hashlib.sha256(raw).hexdigest(), _key_or_none(raw)):
        raise CalibrationError(
            f"the plan {path} is not the one it ran (plan_sha256 {want[:12]}… differs)", file=run_file
        )
    try:
        doc = json.loads(raw)
        return Shape.of_json(doc), learner_key(doc)
    except (ValueError, KeyError, TypeError, UnicodeDecodeError) as e:
        raise CalibrationError(f"not a plan ({type(e).__name__}: {e})", file=path) from None


def _key_or_none(raw: bytes) -> str | None:
    try:
        return training_key(raw.decode("utf-8"))
    except (ValueError, UnicodeDecodeError, AttributeError):
        return None


def _curriculum_records(
    shape: Shape,
    task: str,
    method: str,
    tasks: dict[str, tuple[int, bool]],
    target: tuple[int, bool],
    where: Path,
) -> tuple[Record, ...]:
    ids = {v.id for v in shape.sources}
    missing = ids - tasks.keys()
    if missing:
        raise CalibrationError(f"its tasks lack the plan's sources {sorted(missing)}", file=where)
    out = [
        Record("source", source_x(shape, v.id), tasks[v.id][0], tasks[v.id][1], task, method)
        for v in shape.sources
    ]
    x0 = scratch_x(shape)
    if shape.sources:
        out.append(Record("transfer", transfer_x(shape), target[0], target[1], task, method, x0))
    else:
        out.append(Record("scratch", x0, target[0], target[1], task, method))
    return tuple(out)


def _bench_run(root: Path, path: Path) -> Run | tuple[str, str]:
    doc = _load_json(path)
    if not isinstance(doc, dict) or doc.get("schema") != BENCH_SCHEMA:
        raise CalibrationError(f"not an `agcl bench` run file (schema {BENCH_SCHEMA})", file=path)
    try:
        task, method, res = str(doc["task"]), str(doc["method"]), doc["result"]
        shape, learner = _shape(root / str(doc["plan"]), doc.get("plan_sha256"), path)
        if not has_features(shape):
            return shape.env, str(path)
        platform = doc.get("platform") or {}
        total, reached = int(res["time_to_threshold"]), bool(res["reached"])
        if method == "scratch":
            records: tuple[Record, ...] = (Record("scratch", scratch_x(shape), total, reached, task, method),)
        elif method.startswith("agcl-"):
            tasks = {
                str(k): (int(v["interactions"]), bool(v["reached"]))
                for k, v in res["details"]["tasks"].items()
            }
            own = total - int(res["source_interactions"])
            records = _curriculum_records(shape, task, method, tasks, (own, reached), path)
        else:
            x0 = scratch_x(shape)
            records = (Record("method", method_x(shape), total, reached, task, method, x0),)
    except (KeyError, TypeError, ValueError) as e:
        raise CalibrationError(f"not an `agcl bench` run file ({type(e).__name__}: {e})", file=path) from None
    return Run.of(task, method, path, shape, records, total, reached, platform, learner)


def _run_plan(folder: Path, sha: str, results: Path) -> Path:
    candidates = [folder / "plan.json", *sorted(folder.glob("*.json")), *sorted(folder.parent.glob("*.json"))]
    for p in candidates:
        if p.name == "results.json" or not p.is_file():
            continue
        try:
            if hashlib.sha256(p.read_bytes()).hexdigest() == sha:
                return p
        except OSError:
            continue
    raise CalibrationError(
        f"cannot find the plan it ran (sha256 {sha[:12]}…) in {folder} or {folder.parent}",
        file=results,
        hints=(f"copy the plan `agcl run` was given into {folder} as plan.json",),
    )


def _agcl_run(folder: Path) -> Run | tuple[str, str]:
    path = folder / "results.json"
    doc = _load_json(path)
    if not isinstance(doc, dict) or doc.get("schema") != RESULTS_SCHEMA:
        raise CalibrationError(f"not an `agcl run` results file (schema {RESULTS_SCHEMA})", file=path)
    try:
        plan = doc["plan"]
        shape, learner = _shape(_run_plan(folder, str(plan["plan_sha256"]), path), None, path)
        if not has_features(shape):
            return shape.env, str(path)
        target = doc["target"]
        total, reached = int(target["time_to_threshold"]), bool(target["reached"])
        task = str(plan["task_name"])
        if plan["kind"] == "scratch":
            method = "scratch"
            records: tuple[Record, ...] = (Record("scratch", scratch_x(shape), total, reached, task, method),)
        else:
            method = f"agcl-{plan['kind']}"
            tasks = {
                str(t["vertex_id"]): (int(t["interactions"]), bool(t["reached_threshold"]))
                for t in doc["tasks"]
                if not t["is_target"]
            }
            own = total - int(doc["curriculum_interactions"])
            records = _curriculum_records(shape, task, method, tasks, (own, reached), path)
        platform = doc.get("platform") or {}
    except (KeyError, TypeError, ValueError) as e:
        raise CalibrationError(
            f"not an `agcl run` results file ({type(e).__name__}: {e})", file=path
        ) from None
    return Run.of(task, method, path, shape, records, total, reached, platform, learner)


def read_runs(folders: Sequence[Path]) -> Reading:
    """Every finished run in `folders`; CalibrationError for a folder that holds none, or when the runs'
    plans train with different learner settings (`learner_key`; plans without a `training` section are
    taken to agree with any)."""
    reading = Reading()
    for folder in folders:
        if not folder.is_dir():
            raise CalibrationError("not a folder", file=folder)
        found: list[Run | tuple[str, str]] = []
        if (folder / "runs").is_dir():
            for seed in sorted((folder / "runs").glob("*/*/seed-*")):
                if (seed / "result.json").is_file():
                    found.append(_bench_run(folder, seed / "result.json"))
                elif seed.is_dir():
                    reading.unfinished += 1
        elif (folder / "results.json").is_file():
            found.append(_agcl_run(folder))
        if not found:
            raise CalibrationError(
                "holds no finished runs: no runs/<task>/<method>/seed-<s>/result.json (`agcl bench --out"
                " DIR`) and no results.json (`agcl run --out DIR`)",
                file=folder,
                hints=("give the folder an `agcl bench` or `agcl run` wrote, once a run in it has finished",),
            )
        for r in found:
            if isinstance(r, Run):
                reading.runs.append(r)
            else:
                reading.skipped_env[r[0]] += 1
    settings: dict[str, Run] = {}
    for r in reading.runs:
        if r.learner is not None:
            settings.setdefault(r.learner, r)
    if len(settings) > 1:
        raise CalibrationError(
            "the runs train with different learner settings, which one cost model cannot describe: "
            + "; ".join(f"{r.source}: {key}" for key, r in settings.items()),
            file=", ".join(str(f) for f in folders),
            hints=("calibrate the folders of each learner setting separately",),
        )
    return reading


# ---- the fit and its account ----------------------------------------------------------------------------
def _residuals(model: CostModel, runs: Sequence[Run]) -> dict[str, list[float]]:
    """log(measured) − predicted μ of every record the fit could use, by part ("method:<name>" for the
    baselines); records of a part the model lacks are left out."""
    out: dict[str, list[float]] = {}
    parts, scratch = model.parts, model.parts.get("scratch")
    for run in runs:
        for r in run.records:
            if not r.reached and r.part != "source":
                continue
            key = r.part if r.part != "method" else f"method:{r.method}"
            if r.part in ("source", "scratch"):
                if r.part not in parts:
                    continue
                mu = parts[r.part].mean(r.x)
            else:
                part = parts.get("transfer") if r.part == "transfer" else model.methods.get(r.method)
                if part is None or scratch is None:
                    continue
                mu = scratch.mean(r.target_x or {}) + part.mean(r.x)
            out.setdefault(key, []).append(math.log(max(r.interactions, 1)) - mu)
    return out


def _rms(xs: Sequence[float]) -> float:
    return math.sqrt(sum(x * x for x in xs) / len(xs))


def km_median(values: Sequence[tuple[int, bool]]) -> float | None:
    """The Kaplan–Meier median of (interactions, reached) pairs, a run that did not reach its threshold
    censored at what it spent: the least time at which the estimated share not yet there is ≤ ½ (None when
    it never falls that far)."""
    at_risk, surv = len(values), 1.0
    for t, ok in sorted(values, key=lambda v: (v[0], not v[1])):  # events before censorings at a tie
        if ok:
            surv *= 1.0 - 1.0 / at_risk
            if surv <= 0.5:
                return float(t)
        at_risk -= 1
    return None


def predicted_total(model: CostModel, method: str, shape: Shape) -> LogNormal | None:
    """The model's total for a run of `method` on `shape`: the target alone for `scratch`, the curriculum's
    total (sources + target after transfer) for `agcl-*`, a baseline's own part otherwise; None when the
    model cannot predict it."""
    if method == "scratch":
        return model.alone(shape)
    if method.startswith("agcl-"):
        p = model.predict(shape)
        return None if p is None else p.total
    return model.method(method, shape)


def checks(model: CostModel, runs: Sequence[Run]) -> list[dict[str, Any]]:
    """Per task and method: the model's median against the measured median (in-sample)."""
    out = []
    for task, method in sorted({(r.task, r.method) for r in runs}):
        rs = [r for r in runs if (r.task, r.method) == (task, method)]
        pred = predicted_total(model, method, rs[0].shape)
        med = km_median([(r.total, r.reached) for r in rs])
        out.append(
            {
                "task": task,
                "method": method,
                "runs": len(rs),
                "reached": sum(r.reached for r in rs),
                "measured_km_median": med,
                "predicted_median": None if pred is None else round(pred.median),
                "predicted_log_sd": None if pred is None else round(pred.sd, 4),
            }
        )
    return out


def leave_one_task_out(runs: Sequence[Run]) -> dict[str, Any] | None:
    """RMS log error of each part on the records of a task, fitted without that task (≥ 2 tasks)."""
    tasks = sorted({r.task for r in runs})
    if len(tasks) < 2:
        return None
    errs: dict[str, list[float]] = {}
    unpredicted = 0
    for t in tasks:
        model = fit_runs([r for r in runs if r.task != t])
        held = [r for r in runs if r.task == t]
        res = _residuals(model, held)
        for k, v in res.items():
            errs.setdefault(k, []).extend(v)
        usable = sum(1 for r in held for rec in r.records if rec.reached or rec.part == "source")
        unpredicted += usable - sum(len(v) for v in res.values())
    return {
        "tasks": tasks,
        "rms_log_error": {k: round(_rms(v), 4) for k, v in sorted(errs.items())},
        "records": {k: len(v) for k, v in sorted(errs.items())},
        "records_not_predictable": unpredicted,
    }


def fit_runs(runs: Sequence[Run]) -> CostModel:
    return fit([rec for r in runs for rec in r.records], CRAFTING_ID)


def calibrate(folders: Sequence[Path], names: Sequence[str] | None = None) -> tuple[CostModel, Reading]:
    """Read the folders, fit, and describe the fit (the model's `fit` section)."""
    reading = read_runs(folders)
    if not reading.runs:
        envs = ", ".join(sorted(reading.skipped_env))
        raise CalibrationError(
            f"no run the model can use: the runs are on {envs}; only {CRAFTING_ID} has a cost model",
            file=", ".join(str(f) for f in folders),
        )
    model = fit_runs(reading.runs)
    per = Counter(f"{r.task}/{r.method}" for r in reading.runs)
    recs = Counter(f"{r.task}/{r.method}/{rec.part}" for r in reading.runs for rec in r.records)
    res = _residuals(model, reading.runs)
    description = {
        "dirs": list(names) if names is not None else [str(f) for f in folders],
        "runs": dict(sorted(per.items())),
        "records": dict(sorted(recs.items())),
        "unfinished_runs_skipped": reading.unfinished,
        "runs_on_other_environments_skipped": dict(sorted(reading.skipped_env.items())),
        "agcl_versions": sorted({r.version for r in reading.runs if r.version}),
        "source_commits": sorted({r.commit for r in reading.runs if r.commit}),
        "quality": {
            "residual_sd": {k: round(_part_sd(model, k), 4) for k in sorted(res)},
            "rms_log_residual": {k: round(_rms(v), 4) for k, v in sorted(res.items())},
            "leave_one_task_out": leave_one_task_out(reading.runs),
            "checks": checks(model, reading.runs),
        },
    }
    return CostModel(model.environment, model.parts, model.methods, description), reading


def _part_sd(model: CostModel, key: str) -> float:
    if key.startswith("method:"):
        return model.methods[key.removeprefix("method:")].sd
    return model.parts[key].sd


def summary(model: CostModel, reading: Reading) -> str:
    """What `agclc calibrate` prints: the data, each part's coefficients, and the fit's quality."""
    f = model.fit
    lines = [f"fitted on {len(reading.runs)} runs from {', '.join(f['dirs'])}:"]
    lines += [f"  {k}: {n} runs" for k, n in f["runs"].items()]
    if reading.unfinished:
        lines.append(f"  {reading.unfinished} unfinished runs (no result.json) skipped")
    for env, n in f["runs_on_other_environments_skipped"].items():
        lines.append(f"  {n} runs on {env} skipped (no cost model for it)")
    lines.append(
        f"  agcl {', '.join(f['agcl_versions']) or '(unrecorded)'}; commits "
        f"{', '.join(c[:10] for c in f['source_commits']) or '(unrecorded)'}"
    )
    parts = [*model.parts.items(), *((f"method:{m}", p) for m, p in sorted(model.methods.items()))]
    for name, p in parts:
        note = []
        if p.censored:
            note.append(f"{p.censored} censored at what they spent")
        if p.unreached:
            note.append(f"{p.unreached} unreached kept at what they spent")
        if p.sd_assumed:
            note.append(f"sd assumed {p.sd:g}: no degree of freedom")
        extra = f" ({'; '.join(note)})" if note else ""
        lines.append(f"{name}: {p.records} records, residual sd {p.sd:.3f} (log){extra}")
        for feat, c in zip(p.features, p.coef, strict=True):
            prior = PRIORS[feat]
            psd = p.posterior_sd(feat)
            c += 0.0  # no "-0.0000"
            if prior is None:
                at = "  (a 12×12 world, no objects, 4 steps)" if name in ("source", "scratch") else ""
                lines.append(f"  {feat:14s} {c:9.4f} ± {psd:.4f}{at}")
            else:
                held = "  (not identified: at its prior)" if psd > 0.8 * prior[1] else ""
                lines.append(f"  {feat:14s} {c:9.4f} ± {psd:.4f}   prior {prior[0]:g} ± {prior[1]:g}{held}")
    q = f["quality"]
    loto = q["leave_one_task_out"]
    if loto is None:
        lines.append("leave-one-task-out: not computed (one task in the data)")
    else:
        errs = ", ".join(f"{k} {v:.3f}" for k, v in loto["rms_log_error"].items())
        lines.append(f"leave-one-task-out RMS log error: {errs}")
    lines.append("in-sample medians (interactions to the target's threshold, sources included):")
    for c in q["checks"]:
        km = c["measured_km_median"]
        measured = "not reached by half" if km is None else f"{km:,.0f}"
        pred = "no prediction" if c["predicted_median"] is None else f"predicted {c['predicted_median']:,}"
        lines.append(
            f"  {c['task']}/{c['method']}: Kaplan–Meier median {measured} ({c['reached']}/{c['runs']}"
            f" reached), {pred}"
        )
    return "\n".join(lines) + "\n"
