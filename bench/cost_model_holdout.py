"""The total-cost model's accuracy on tasks it was not fitted on: leave one task out, predict its totals.

    .venv/bin/python bench/cost_model_holdout.py RUN_DIR...

RUN_DIR: `agcl bench` output folders (or `agcl run` folders), as `agclc calibrate` reads them
(`solver.calibrate.read_runs`; runs whose plans train with different learner settings are refused, E108).
For each task in them, the model is fitted (`solver.calibrate.fit_runs`, the fit `agclc calibrate` makes)
on the runs of every *other* task, and predicts each of the held-out task's cells (task × method): the
total interactions to the target's threshold, sources included (`solver.calibrate.predicted_total`:
`scratch` the target alone, `agcl-*` the plan as run, sources + target after transfer, any other method
such as `gsrs` its baseline part). A prediction is a log-normal; the table gives its median and its
16–84 % band (median · e^∓sd). Where the cell's runs ran different plans (a noisy task compiles one per
seed), the cell's prediction is the log-normal with the mean and variance, in log space, of the runs'
mixture of predictions.

Measured: the Kaplan–Meier median of the cell's totals (`agcl.bench.survival.kaplan_meier`), a run that
never reached the threshold censored at what it spent; and the plain mean over the runs that reached it
(which ignores the censored runs, so it is low when some are). The log error is log(predicted median /
KM median); "in band" is whether the KM median lies in the predicted 16–84 % band. A cell whose KM median
is not reached (at most half its runs reached the threshold) has only a lower bound, the most any of its
runs spent: its log error is then an upper bound ("< x") and it is left out of the RMS. The RMS log error
is over the cells with a KM median and a prediction, overall and per method.

The fit itself (`solver.total_cost`) enters a target that never reached its threshold as censored at what
it spent (a Tobit likelihood), so a task whose scratch runs all fail still says "more than this".
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from agcl.bench.survival import kaplan_meier
from solver.calibrate import CalibrationError, Run, fit_runs, predicted_total, read_runs
from solver.total_cost import CostModel, LogNormal


@dataclass(frozen=True, slots=True)
class Cell:
    """One held-out task × method: what was measured, what the model fitted without the task predicted."""

    task: str
    method: str
    runs: int
    reached: int
    km_median: float | None  # None: not reached by half
    most_spent: int  # the largest total of its runs (the KM median's lower bound when it is None)
    mean_reached: float | None  # mean total of the runs that reached the threshold
    predicted: LogNormal | None  # None: the model fitted without the task cannot predict it
    fit_tasks: tuple[str, ...]  # the tasks whose runs the model was fitted on

    @property
    def log_error(self) -> float | None:
        """log(predicted median / KM median); None without both."""
        if self.predicted is None or self.km_median is None:
            return None
        return self.predicted.mu - math.log(self.km_median)

    @property
    def in_band(self) -> bool | None:
        """Whether the KM median is in the predicted 16–84 % band; None when it cannot be told."""
        p = self.predicted
        if p is None:
            return None
        if self.km_median is None:  # the median is above most_spent
            return False if p.high < self.most_spent else None
        return p.low <= self.km_median <= p.high


def mixture(preds: Sequence[LogNormal]) -> LogNormal:
    """The log-normal with the log-space mean and variance of an equal mixture of `preds`."""
    mu = sum(p.mu for p in preds) / len(preds)
    var = sum(p.sd**2 + (p.mu - mu) ** 2 for p in preds) / len(preds)
    return LogNormal(mu, math.sqrt(var))


def _predict(model: CostModel, method: str, runs: Sequence[Run]) -> LogNormal | None:
    preds = [predicted_total(model, method, r.shape) for r in runs]
    if any(p is None for p in preds):
        return None
    return mixture([p for p in preds if p is not None])


def holdout(runs: Sequence[Run]) -> list[Cell]:
    """Each task's cells, predicted by the model fitted on the runs of every other task (sorted by task,
    then method)."""
    cells: list[Cell] = []
    tasks = sorted({r.task for r in runs})
    for task in tasks:
        train = [r for r in runs if r.task != task]
        model = fit_runs(train) if train else None
        fit_tasks = tuple(sorted({r.task for r in train}))
        held = [r for r in runs if r.task == task]
        for method in sorted({r.method for r in held}):
            rs = [r for r in held if r.method == method]
            km = kaplan_meier([float(r.total) for r in rs], [not r.reached for r in rs])
            ok = [r.total for r in rs if r.reached]
            cells.append(
                Cell(
                    task,
                    method,
                    len(rs),
                    len(ok),
                    km.median,
                    max(r.total for r in rs),
                    sum(ok) / len(ok) if ok else None,
                    None if model is None else _predict(model, method, rs),
                    fit_tasks,
                )
            )
    return cells


def rms(values: Sequence[float]) -> float | None:
    return math.sqrt(sum(v * v for v in values) / len(values)) if values else None


def table(cells: Sequence[Cell]) -> str:
    """The cells as a Markdown table, then the RMS log errors."""
    lines = [
        "| held-out task | method | reached | measured KM median | mean of reached | predicted median"
        " | 16–84 % band | log(pred/measured) | in band |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c in cells:
        p = c.predicted
        km = f"{c.km_median:,.0f}" if c.km_median is not None else f"> {c.most_spent:,} (not reached by half)"
        mean = f"{c.mean_reached:,.0f}" if c.mean_reached is not None else "—"
        if p is None:
            pred = band = err = "no prediction"
        else:
            pred = f"{p.median:,.0f}"
            band = f"{p.low:,.0f} – {p.high:,.0f}"
            e = c.log_error
            err = f"{e:+.2f}" if e is not None else f"< {p.mu - math.log(c.most_spent):+.2f}"
        inside = {True: "yes", False: "no", None: "?"}[c.in_band]
        lines.append(
            f"| {c.task} | {c.method} | {c.reached}/{c.runs} | {km} | {mean} | {pred} | {band} | {err}"
            f" | {inside} |"
        )
    errs = [e for c in cells if (e := c.log_error) is not None]
    told = [c.in_band for c in cells if c.in_band is not None and c.km_median is not None]
    overall = rms(errs)
    lines.append("")
    lines.append(
        f"RMS log error over {len(errs)} cells with a KM median and a prediction: "
        + ("—" if overall is None else f"{overall:.3f} (×{math.exp(overall):.2f})")
        + f"; KM median inside the 16–84 % band in {sum(told)}/{len(told)}"
    )
    for method in sorted({c.method for c in cells}):
        es = [e for c in cells if c.method == method and (e := c.log_error) is not None]
        r = rms(es)
        if r is not None:
            lines.append(f"  {method}: RMS log error {r:.3f} over {len(es)} cells")
    left = [c for c in cells if c.log_error is None]
    for c in left:
        why = "no prediction" if c.predicted is None else "KM median not reached"
        lines.append(f"  left out: {c.task}/{c.method} ({why})")
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dirs", nargs="+", type=Path, help="agcl bench (or agcl run) output folders")
    args = ap.parse_args(argv)
    try:
        reading = read_runs(args.dirs)
    except CalibrationError as e:
        print(e, file=sys.stderr)
        return 2
    tasks = sorted({r.task for r in reading.runs})
    print(f"{len(reading.runs)} runs of {len(tasks)} tasks ({', '.join(tasks)}); each task predicted by the")
    print("model fitted on the others' runs (interactions to the target's threshold, sources included)")
    print()
    print(table(holdout(reading.runs)), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
