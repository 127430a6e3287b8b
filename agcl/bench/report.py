"""What a benchmark reports, as pure functions of its runs: per-method statistics, the comparison of the best
AGCL variant with the best other method of each task, table.md, the results.json document, curves.png and
survival.png. The statistics themselves are `agcl.bench.survival`'s (definitions there).

Time to threshold is censored data: a run that never reached the threshold (marked "*") stops at its bound,
the interactions it spent, a lower bound of its true time. The primary numbers treat it as such: per
(task, method) the Kaplan–Meier median time to threshold with its 95 % log-log CI (None: not reached /
unbounded), and per task the log-rank test of the best AGCL variant against the best other method (best:
lowest KM median; ties broken by more seeds reached, then the mean time, then the name). Final success (the
target's rolling success at the end of the budget) is summarised by its IQM over the seeds with a
percentile-bootstrap CI, compared by the probability of improvement P(AGCL > other) + ½ P(=) with its
bootstrap CI, and aggregated over tasks (two or more) by a stratified bootstrap. Secondary, kept for
continuity: the mean, std and median of the censored-at-bound times and Welch's t-test on them
(`scipy.stats.ttest_ind(equal_var=False)`), which understates a difference when the slower method censors.
CPU time: per run (mean) and per cell (the sum over its seeds). Curves: the target's success against every
interaction counted, each seed interpolated onto a common grid (held at its last value to the budget) and
averaged over the seeds from the first grid point where every seed's curve has begun (a curriculum's begins
after its source tasks, as in the paper's Fig. 3); survival.png: the fraction of seeds that reached the
threshold against interactions, 1 − KM.
"""

from __future__ import annotations

import dataclasses
import io
import math
import statistics
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from agcl.bench import survival
from agcl.bench.survival import Interval
from runtime.baselines import MethodResult

AGCL_PREFIX = "agcl-"
CENSORED_MARK = "*"
NOT_REACHED = "not reached"
UNBOUNDED = "∞"
ALPHA = 0.05  # the log-rank test's level for the verdict
GRID_POINTS = 301
SCHEMA = "agcl-bench/2"


@dataclass(frozen=True, slots=True)
class Run:
    """One finished (task, method, seed) job."""

    task: str
    result: MethodResult
    noise_seed: int | None = None  # the noise seed its plan was compiled with (None: no noise)
    plan: str | None = None  # the plan file, relative to the benchmark directory
    source_commit: str | None = None  # the code it trained with (its run file's platform; None: not recorded)
    kernels: str | None = None  # the fingerprint of the numeric kernels it trained on (runtime.kernels)


@dataclass(frozen=True, slots=True)
class MethodStats:
    """One (task, method) cell over its seeds; per-seed tuples in seed order."""

    task: str
    method: str
    runs: int
    reached: int
    seeds: tuple[int, ...]
    times: tuple[int, ...]  # time to threshold per seed (censored runs: the interactions they spent)
    censored: tuple[bool, ...]
    km_median: float | None  # Kaplan–Meier median time to threshold; None: not reached
    km_ci: Interval  # its 95 % CI (log-log); a None end is unbounded
    final_successes: tuple[float, ...]  # per seed (a non-finite value as 0)
    iqm: float | None  # interquartile mean of final success
    iqm_ci: Interval  # its 95 % percentile-bootstrap CI
    final_success: float  # mean success at the end of the budget
    cpu_time_s: float  # mean CPU seconds per run
    cell_cpu_time_s: float  # CPU seconds of all the cell's runs
    wall_time_s: float  # mean
    # secondary: the times with censored runs at their bound
    mean: float
    std: float  # sample standard deviation (0 with one seed)
    median: float
    # a curriculum's runs whose target started from scratch (every source it transfers from dropped), and
    # the runs that record where their target started (`details.target_start`)
    scratch_targets: int = 0
    starts_recorded: int = 0


@dataclass(frozen=True, slots=True)
class Aggregate:
    """One method's final success over every task it ran (two or more tasks): IQM of all its runs, CI from
    the stratified bootstrap (seeds resampled within each task)."""

    method: str
    tasks: int
    runs: int
    iqm: float | None
    iqm_ci: Interval


@dataclass(frozen=True, slots=True)
class Comparison:
    """The best AGCL variant against the best other method of one task: the log-rank test of their times to
    threshold (primary), the probability of improvement of final success, Welch's t-test (secondary)."""

    task: str
    agcl: str
    other: str
    agcl_km_median: float | None
    other_km_median: float | None
    agcl_reached: int
    other_reached: int
    logrank_z: float | None  # > 0: the AGCL variant reaches the threshold sooner; z² is the χ² statistic
    logrank_p: float | None  # None: undefined (no run reached the threshold, or no variance)
    improvement: float | None  # P(AGCL's final success > other's) + ½ P(=)
    improvement_ci: Interval
    agcl_mean: float  # secondary: censored runs at their bound
    other_mean: float
    welch_t: float | None  # None: undefined (fewer than two runs a side, or no variance on either side)
    welch_p: float | None
    welch_df: float | None
    welch_note: str
    ratio: survival.MedianRatio  # the other's KM median over the AGCL variant's (> 1: AGCL needs fewer)

    @property
    def verdict(self) -> str:
        if self.logrank_p is None or self.logrank_z is None:
            why = (
                "no run reached the threshold" if not self.agcl_reached + self.other_reached else "undefined"
            )
            return f"no log-rank test ({why})"
        p = _p(self.logrank_p)
        if self.logrank_p >= ALPHA:
            return f"no significant difference (log-rank p = {p})"
        faster, slower = (self.agcl, self.other) if self.logrank_z > 0 else (self.other, self.agcl)
        return f"{faster} reaches the threshold sooner than {slower} (log-rank p = {p})"


def method_stats(runs: Sequence[Run]) -> list[MethodStats]:
    """One row per (task, method), in first-seen order of tasks and methods."""
    groups: dict[tuple[str, str], list[MethodResult]] = {}
    for run in runs:
        groups.setdefault((run.task, run.result.method), []).append(run.result)
    rows = []
    for (task, method), results in groups.items():
        results = sorted(results, key=lambda r: r.seed)
        times = tuple(r.time_to_threshold for r in results)
        censored = tuple(r.censored for r in results)
        finals = tuple(_finite(r.final_success, 0.0) for r in results)
        km = survival.kaplan_meier(times, censored)
        iqm = survival.iqm_estimate(finals)
        rows.append(
            MethodStats(
                task=task,
                method=method,
                runs=len(results),
                reached=sum(r.reached for r in results),
                seeds=tuple(r.seed for r in results),
                times=times,
                censored=censored,
                km_median=km.median,
                km_ci=km.ci,
                final_successes=finals,
                iqm=iqm.value,
                iqm_ci=iqm.ci,
                final_success=statistics.fmean(finals),
                cpu_time_s=statistics.fmean(r.cpu_time_s for r in results),
                cell_cpu_time_s=math.fsum(r.cpu_time_s for r in results),
                wall_time_s=statistics.fmean(r.wall_time_s for r in results),
                mean=statistics.fmean(times),
                std=statistics.stdev(times) if len(times) > 1 else 0.0,
                median=float(statistics.median(times)),
                scratch_targets=sum(r.details.get("target_start") == "scratch" for r in results),
                starts_recorded=sum("target_start" in r.details for r in results),
            )
        )
    return rows


def best(stats: Sequence[MethodStats]) -> MethodStats:
    """The lowest KM median (not reached: last); then more seeds reached, the lower mean, the name."""
    return min(
        stats,
        key=lambda s: (s.km_median if s.km_median is not None else math.inf, -s.reached, s.mean, s.method),
    )


def compare(stats: Sequence[MethodStats]) -> list[Comparison]:
    """Per task with both an AGCL variant and another method: the best of each side, compared."""
    out = []
    for task in dict.fromkeys(s.task for s in stats):
        mine = [s for s in stats if s.task == task]
        agcl = [s for s in mine if s.method.startswith(AGCL_PREFIX)]
        other = [s for s in mine if not s.method.startswith(AGCL_PREFIX)]
        if not agcl or not other:
            continue
        a, b = best(agcl), best(other)
        test = survival.logrank(a.times, a.censored, b.times, b.censored)
        poi = survival.probability_of_improvement(a.final_successes, b.final_successes)
        t, p, df, note = _welch(a, b)
        out.append(
            Comparison(
                task=task,
                agcl=a.method,
                other=b.method,
                agcl_km_median=a.km_median,
                other_km_median=b.km_median,
                agcl_reached=a.reached,
                other_reached=b.reached,
                logrank_z=test.statistic,
                logrank_p=test.p,
                improvement=poi.value,
                improvement_ci=poi.ci,
                agcl_mean=a.mean,
                other_mean=b.mean,
                welch_t=t,
                welch_p=p,
                welch_df=df,
                welch_note=note,
                ratio=survival.median_ratio(_km(a), _km(b), max(a.times), max(b.times)),
            )
        )
    return out


def _km(s: MethodStats) -> survival.KaplanMeier:
    return survival.KaplanMeier(s.runs, s.reached, s.km_median, s.km_ci)


def _welch(a: MethodStats, b: MethodStats) -> tuple[float | None, float | None, float | None, str]:
    """Welch's t-test on the censored-at-bound times: t, p, df and a note."""
    from scipy import stats as scipy_stats

    if a.runs < 2 or b.runs < 2:
        return None, None, None, "needs at least two seeds per method"
    if a.std == 0.0 and b.std == 0.0:
        return None, None, None, "no variance on either side"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # one side constant: "precision loss" in its moments
        res = scipy_stats.ttest_ind(a.times, b.times, equal_var=False)
    t, p = _finite(float(res.statistic)), _finite(float(res.pvalue))
    df = _finite(float(res.df)) if hasattr(res, "df") else None
    censored = any(a.censored) or any(b.censored)
    return t, p, df, "censored runs at their bound" if censored else "no censored runs"


def aggregate(stats: Sequence[MethodStats]) -> list[Aggregate]:
    """Per method, over the tasks it ran, when the stats cover two or more tasks (else nothing)."""
    if len({s.task for s in stats}) < 2:
        return []
    out = []
    for method in dict.fromkeys(s.method for s in stats):
        cells = [s for s in stats if s.method == method]
        est = survival.iqm_stratified([s.final_successes for s in cells])
        out.append(Aggregate(method, len(cells), sum(s.runs for s in cells), est.value, est.ci))
    return out


def _p(p: float) -> str:
    return f"{p:.3g}"


def _count(x: float | None, none: str = UNBOUNDED) -> str:
    return none if x is None else f"{x:,.0f}"


def _fraction(x: float | None) -> str:
    return "n/a" if x is None else f"{x:.2f}"


def km_text(median: float | None, ci: Interval) -> str:
    """'12,000 [9,000–20,000]'; 'not reached' for no median, '∞' for an unbounded end."""
    return f"{_count(median, NOT_REACHED)} [{_count(ci[0])}–{_count(ci[1])}]"


def estimate_text(value: float | None, ci: Interval) -> str:
    return f"{_fraction(value)} [{_fraction(ci[0])}–{_fraction(ci[1])}]"


def ratio_text(r: survival.MedianRatio) -> str:
    """B's KM median over A's: '1.77× [0.545–∞]'; '≥ 9.15×' where B's median was not reached (a lower
    bound), '≤ 0.57×' where A's was not (an upper bound); 'undefined' where neither was."""
    if r.value is None:
        return "undefined"
    if r.bound != "estimate":
        return f"{'≥' if r.bound == 'at least' else '≤'} {r.value:.3g}×"
    low, high = ("?" if r.ci[0] is None else f"{r.ci[0]:.3g}"), ("∞" if r.ci[1] is None else f"{r.ci[1]:.3g}")
    return f"{r.value:.3g}× [{low}–{high}]"


def comparison_line(c: Comparison) -> str:
    if c.welch_t is not None and c.welch_p is not None:
        welch = f"t = {c.welch_t:.3f}, p = {_p(c.welch_p)}"
        if c.welch_df is not None:
            welch += f", df = {c.welch_df:.1f}"
        welch += f" ({c.welch_note})"
    else:
        welch = f"undefined ({c.welch_note})"
    return (
        f"{c.task}: best AGCL {c.agcl} (KM median {_count(c.agcl_km_median, NOT_REACHED)}) vs best other "
        f"{c.other} (KM median {_count(c.other_km_median, NOT_REACHED)}; {c.other}'s over {c.agcl}'s: "
        f"{ratio_text(c.ratio)}): {c.verdict}; "
        f"P({c.agcl} final success > {c.other}) = {estimate_text(c.improvement, c.improvement_ci)}; "
        f"secondary, Welch's t-test on the times: {welch}"
    )


def provenance(runs: Sequence[Run]) -> dict[str, str]:
    """Per task, the code and kernels its runs trained with and how many runs each: "trained at e9b3d72,
    kernels 47a97c83b5b9b1ac (30 runs)"; several entries when the runs were made apart."""
    groups: dict[str, dict[tuple[str, str], int]] = {}
    for run in runs:
        key = (
            run.source_commit[:7] if run.source_commit else "an unrecorded commit",
            run.kernels or "unrecorded",
        )
        counts = groups.setdefault(run.task, {})
        counts[key] = counts.get(key, 0) + 1
    return {
        task: "; ".join(f"trained at {c}, kernels {k} ({n} runs)" for (c, k), n in sorted(counts.items()))
        for task, counts in groups.items()
    }


def scratch_target_line(s: MethodStats) -> str:
    """Where a curriculum's target started from scratch: its sources were trained and then not used."""
    return (
        f"{s.method}: the target started from scratch on {s.scratch_targets} of {s.starts_recorded} seeds "
        "(every source it transfers from missed its threshold and was dropped), so those runs are a scratch "
        "target after the cost of their sources"
    )


def table_markdown(
    stats: Sequence[MethodStats],
    comparisons: Sequence[Comparison],
    tasks: Mapping[str, Mapping[str, Any]],
    origins: Mapping[str, str] | None = None,
) -> str:
    """table.md: per task and method; `tasks` maps a task name to its `budget` and `threshold` dict,
    `origins` a task to where its runs come from (`provenance`)."""
    lines = []
    for task in dict.fromkeys(s.task for s in stats):
        info = tasks.get(task, {})
        th = info.get("threshold")
        where = f", threshold {th['metric']} ≥ {th['value']} over {th['window']} episodes" if th else ""
        origin = f"; {origins[task]}" if origins and task in origins else ""
        lines += [f"## {task}", "", f"budget {info.get('budget', 0):,} interactions{where}{origin}", ""]
        lines += [
            "| method | reached | KM median [95 % CI] | per seed | IQM final success [95 % CI] "
            "| CPU s per run | CPU s per cell |",
            "|---|---|---|---|---|---|---|",
        ]
        for s in (s for s in stats if s.task == task):
            per_seed = ", ".join(
                f"{t:,}{CENSORED_MARK if c else ''}" for t, c in zip(s.times, s.censored, strict=True)
            )
            lines.append(
                f"| {s.method} | {s.reached}/{s.runs} | {km_text(s.km_median, s.km_ci)} | {per_seed} "
                f"| {estimate_text(s.iqm, s.iqm_ci)} | {s.cpu_time_s:,.1f} | {s.cell_cpu_time_s:,.1f} |"
            )
        lines.append("")
        lines += [f"{comparison_line(c)}" for c in comparisons if c.task == task]
        lines += [scratch_target_line(s) for s in stats if s.task == task and s.scratch_targets]
        lines.append("")
    overall = aggregate(stats)
    if overall:
        lines += [
            "## all tasks",
            "",
            "| method | tasks | runs | IQM final success [95 % CI, stratified] |",
            "|---|---|---|---|",
        ]
        lines += [
            f"| {a.method} | {a.tasks} | {a.runs} | {estimate_text(a.iqm, a.iqm_ci)} |" for a in overall
        ]
        lines.append("")
    lines.append(
        f"{CENSORED_MARK} censored: the run never reached the threshold within the budget; its number is the "
        "interactions it spent, a lower bound. KM median: the Kaplan–Meier estimate of the interactions by "
        "which half the seeds reach the threshold, censored runs counted as still on their way "
        f"({NOT_REACHED}: fewer than half got there); its 95 % CI is read off the curve's log-log band, "
        f"{UNBOUNDED} where the band never falls to one half. IQM final success: the mean of the middle 50 % "
        "of the seeds' success at the end of the run, with a 95 % percentile-bootstrap CI "
        f"({survival.BOOTSTRAP_RESAMPLES:,} resamples of the seeds; over all tasks resampled within each "
        "task). The comparison's log-rank test accounts for censoring and is the primary test; P(A > B) is "
        "the probability that a seed of A ends with higher success than one of B (ties ½); Welch's t-test "
        "takes censored runs at their bound and is secondary. CPU s: per run (mean) and per cell (the sum "
        "over its seeds)."
    )
    return "\n".join(lines) + "\n"


def run_record(run: Run) -> dict[str, Any]:
    """A run as results.json lists it (everything but the curve and the method's details)."""
    r = run.result
    return {
        "task": run.task,
        "method": r.method,
        "seed": r.seed,
        "budget": r.budget,
        "reached": r.reached,
        "censored": r.censored,
        "time_to_threshold": r.time_to_threshold,
        "source_interactions": r.source_interactions,
        "target_interactions": r.target_interactions,
        "final_success": r.final_success,
        "wall_time_s": r.wall_time_s,
        "cpu_time_s": r.cpu_time_s,
        "noise_seed": run.noise_seed,
        "plan": run.plan,
    }


def results_document(
    settings: Mapping[str, Any],
    runs: Sequence[Run],
    stats: Sequence[MethodStats],
    comparisons: Sequence[Comparison],
) -> dict[str, Any]:
    """results.json: strict JSON (non-finite numbers become null)."""
    ordered = sorted(runs, key=lambda r: (r.task, r.result.method, r.result.seed))
    return json_safe(
        {
            "schema": SCHEMA,
            "settings": dict(settings),
            "runs": [run_record(r) for r in ordered],
            "summary": [dataclasses.asdict(s) for s in stats],
            "comparisons": [{**dataclasses.asdict(c), "verdict": c.verdict} for c in comparisons],
            "aggregate": [dataclasses.asdict(a) for a in aggregate(stats)],
        }
    )


def json_safe(value: Any) -> Any:
    """Tuples as lists, NaN and ±inf as None, recursively (for json.dumps(allow_nan=False))."""
    if isinstance(value, float):
        return _finite(value)
    if isinstance(value, Mapping):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return value


def _finite(x: float, default: float | None = None) -> float | None:
    return x if math.isfinite(x) else default


def mean_curve(
    curves: Sequence[Sequence[tuple[int, float]]], budget: int, points: int = GRID_POINTS
) -> tuple[Any, Any, Any]:
    """(grid, mean, std) over the seeds' curves; NaN where some seed's curve has not begun."""
    import numpy as np

    grid = np.linspace(0.0, float(budget), points)
    rows = []
    for curve in curves:
        if not curve:
            rows.append(np.full(points, np.nan))
            continue
        xs = np.array([x for x, _ in curve], dtype=float)
        ys = np.array([y for _, y in curve], dtype=float)
        row = np.interp(grid, xs, ys)  # held at the last value beyond the end
        row[grid < xs[0]] = np.nan
        rows.append(row)
    values = np.array(rows) if rows else np.full((1, points), np.nan)
    started = ~np.isnan(values).any(axis=0)
    mean = np.full(points, np.nan)
    std = np.full(points, np.nan)
    mean[started] = values[:, started].mean(axis=0)
    std[started] = values[:, started].std(axis=0)
    return grid, mean, std


def _task_panels(
    runs: Sequence[Run],
    tasks: Mapping[str, Mapping[str, Any]],
    ylabel: str,
    draw: Callable[[Any, str, Sequence[MethodResult], int, int, Mapping[str, Any]], None],
    legend: str,
) -> bytes:
    """A PNG with one panel per task (first-seen order); `draw(ax, method, results, colour index, budget,
    task info)` draws each method's seeds of the task, and each panel spans the task's budget."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(r.task for r in runs))
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 4.5 * len(names)), squeeze=False)
    for ax, task in zip(axes[:, 0], names, strict=True):
        info = tasks.get(task, {})
        mine = [r for r in runs if r.task == task]
        budget = int(info.get("budget") or max(r.result.budget for r in mine))
        for i, method in enumerate(dict.fromkeys(r.result.method for r in mine)):
            draw(ax, method, [r.result for r in mine if r.result.method == method], i, budget, info)
        ax.set_xlim(0, budget)
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("interactions (source tasks included)")
        ax.set_ylabel(ylabel)
        ax.set_title(task)
        ax.legend(loc=legend)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    return buf.getvalue()


def plot_curves(runs: Sequence[Run], tasks: Mapping[str, Mapping[str, Any]]) -> bytes:
    """curves.png: one panel per task, mean ± std over seeds of each method's target success."""

    def draw(ax: Any, method: str, results: Sequence[MethodResult], i: int, budget: int, info: Any) -> None:
        grid, mean, std = mean_curve([r.curve for r in results], budget)
        ax.plot(grid, mean, color=f"C{i}", linewidth=2, label=f"{method} ({len(results)} seeds)")
        ax.fill_between(
            grid, (mean - std).clip(0, 1), (mean + std).clip(0, 1), color=f"C{i}", alpha=0.2, linewidth=0
        )
        th = info.get("threshold")
        if i == 0 and th and th["metric"] == "success":
            ax.axhline(
                th["value"], color="0.3", linestyle="--", linewidth=1, label=f"threshold {th['value']}"
            )

    return _task_panels(runs, tasks, "target success rate", draw, "lower right")


def plot_survival(runs: Sequence[Run], tasks: Mapping[str, Mapping[str, Any]]) -> bytes:
    """survival.png: one panel per task, each method's fraction of seeds that reached the threshold (1 − KM)
    against the interactions counted (sources included), up to the budget."""

    def draw(ax: Any, method: str, results: Sequence[MethodResult], i: int, budget: int, info: Any) -> None:
        curve = survival.reached_curve(
            [r.time_to_threshold for r in results], [r.censored for r in results], until=budget
        )
        ax.step(
            curve.x,
            curve.fraction,
            where="post",
            color=f"C{i}",
            linewidth=2,
            label=f"{method} ({curve.n} seeds)",
        )
        if i == 0:
            ax.axhline(0.5, color="0.3", linestyle=":", linewidth=1, label="half the seeds (KM median)")

    return _task_panels(runs, tasks, "fraction of seeds that reached the threshold", draw, "best")


def write_report(
    out_dir: Path,
    settings: Mapping[str, Any],
    runs: Sequence[Run],
    tasks: Mapping[str, Mapping[str, Any]],
) -> tuple[str, list[Comparison]]:
    """Writes results.json, table.md, curves.png and survival.png (atomically); returns the table and the
    comparisons. Tables and panels follow the order of `runs` (tasks and methods as first seen)."""
    import json

    from runtime.results import atomic_write_bytes, atomic_write_text

    stats = method_stats(runs)
    comparisons = compare(stats)
    doc = results_document(settings, runs, stats, comparisons)
    table = table_markdown(stats, comparisons, tasks, provenance(runs))
    atomic_write_text(
        out_dir / "results.json", json.dumps(doc, indent=2, sort_keys=True, allow_nan=False) + "\n"
    )
    atomic_write_text(out_dir / "table.md", table)
    atomic_write_bytes(out_dir / "curves.png", plot_curves(runs, tasks))
    atomic_write_bytes(out_dir / "survival.png", plot_survival(runs, tasks))
    return table, comparisons
