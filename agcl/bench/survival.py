"""Statistics for censored time-to-threshold data and for final success over seeds: pure functions over plain
sequences (no bench types), results as frozen dataclasses.

Definitions (a run's time is the interactions until the threshold first held; a censored run never got
there and its time is what it spent, so its true time is larger):

- Kaplan–Meier estimate S(t), the fraction of runs that have not reached the threshold by t
  (`scipy.stats.ecdf` on `scipy.stats.CensoredData`). The KM median is the smallest t with S(t) ≤ 0.5; None
  ("not reached") when S stays above 0.5, as it does when at most half the runs reached the threshold
  before the last censored one stopped. Its 95 % CI comes from the pointwise log-log CI of S (Greenwood's
  variance on the log(−log S) scale, `ecdf(...).sf.confidence_interval(method="log-log")`): lower end = the
  smallest t where the band's lower edge is ≤ 0.5, upper end = the smallest t where its upper edge is ≤ 0.5,
  None (unbounded) when the edge never gets there. The band is undefined where S is 0 or 1: there its lower
  edge is taken as S itself (at S = 0 every edge is 0) and its upper edge as 1 (no information), so a
  sample whose upper edge stays above 0.5 until S drops to 0 has an unbounded CI above — one seed that
  reached at t gives median t, CI [t, ∞). No runs, or none that reached: median and CI None.
- Log-rank test of two samples (`scipy.stats.logrank`, two-sided): z = (O − E) / √V for the first sample,
  O its events (runs that reached), E and V their expectation and variance under "same S"; z² is the usual
  chi-square statistic with one degree of freedom. z > 0: the first sample reaches the threshold sooner.
  None when undefined: an empty sample, no events on either side, or V = 0 (e.g. every run of both samples
  reached at the same moment).
- IQM: the interquartile mean, the mean of the middle 50 % (`scipy.stats.trim_mean(x, 0.25)`, which cuts
  ⌊n/4⌋ values from each end), as rliable (Agarwal et al., 2021) aggregates RL scores. Over several tasks
  the runs of all tasks are pooled, and the CI is a stratified percentile bootstrap: each resample draws
  each task's runs with replacement from that task's own runs.
- Probability of improvement of X over Y: P(X > Y) + ½ P(X = Y) for one run of each, i.e. the
  Mann–Whitney U of X against Y divided by n·m; over several tasks the mean of the per-task values. CI: a
  percentile bootstrap drawing X's and Y's runs independently with replacement (within each task).
- The ratio of two KM medians, B's over A's ("A needs R× fewer interactions than B"): the point value from
  the two medians, and an interval from their CIs, [B's lower end / A's upper end, B's upper end / A's
  lower end], an end None where a CI end it divides by or into is unbounded (conservative: the two CIs'
  coverage is not combined). Where B's median is not reached, S_B stays above 0.5 up to B's last time T_B,
  so B's median (if any) exceeds T_B and the ratio is at least T_B / A's median: a lower bound, marked so.
  Where A's is not reached and B's is, likewise at most B's median / T_A: an upper bound. Undefined (None)
  when neither is reached.
- Every bootstrap uses `BOOTSTRAP_RESAMPLES` resamples from a fresh `numpy.random.default_rng(seed)` with a
  fixed seed, so the same input gives the same CI.
- The survival curve for plots: the fraction of runs that reached the threshold, 1 − S(t), a right-
  continuous step function of the interactions.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

CONFIDENCE = 0.95
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 20240601
_TOL = 1e-9  # S(t) ≤ 0.5 up to rounding: a product of fractions that is exactly ½ counts

Interval = tuple[float | None, float | None]  # None: unbounded (or undefined) at that end


@dataclass(frozen=True, slots=True)
class KaplanMeier:
    n: int
    events: int  # runs that reached the threshold
    median: float | None  # None: not reached (S stays above 0.5)
    ci: Interval  # log-log CI of the median; None ends are unbounded
    confidence: float = CONFIDENCE


@dataclass(frozen=True, slots=True)
class LogRank:
    statistic: float | None  # z for the first sample (> 0: it reaches sooner); z² ~ χ²(1)
    p: float | None  # two-sided; None: undefined

    @property
    def chi2(self) -> float | None:
        return None if self.statistic is None else self.statistic**2


@dataclass(frozen=True, slots=True)
class MedianRatio:
    """B's KM median over A's (definitions: the module's docstring). `bound`: "estimate" (both medians
    reached), "at least" (B's was not: `value` is T_B / A's median) or "at most" (A's was not: B's median /
    T_A). `value` None: undefined (neither was reached)."""

    value: float | None
    bound: str
    ci: Interval


@dataclass(frozen=True, slots=True)
class Estimate:
    """A point estimate with its bootstrap percentile CI (all None for an empty sample)."""

    value: float | None
    ci: Interval
    confidence: float = CONFIDENCE
    resamples: int = BOOTSTRAP_RESAMPLES


@dataclass(frozen=True, slots=True)
class SurvivalCurve:
    """The fraction of `n` runs that reached the threshold: `fraction[i]` from `x[i]` to `x[i + 1]`."""

    x: tuple[float, ...]
    fraction: tuple[float, ...]
    n: int


def _sample(times: Sequence[float], censored: Sequence[bool]) -> Any:
    import numpy as np
    from scipy import stats

    if len(times) != len(censored):
        raise ValueError(f"{len(times)} times but {len(censored)} censoring flags")
    return stats.CensoredData.right_censored(np.asarray(times, dtype=float), np.asarray(censored, dtype=bool))


def kaplan_meier(
    times: Sequence[float], censored: Sequence[bool], confidence: float = CONFIDENCE
) -> KaplanMeier:
    """The KM median time to threshold with its log-log CI (definitions: the module's docstring)."""
    import numpy as np
    from scipy import stats

    n = len(times)
    events = sum(1 for c in censored if not c)
    if n == 0 or events == 0:
        _sample(times, censored)  # the lengths still have to match
        return KaplanMeier(n, events, None, (None, None), confidence)
    sf = stats.ecdf(_sample(times, censored)).sf
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the band is NaN where S is 0 or 1
        band = sf.confidence_interval(confidence_level=confidence, method="log-log")
    t, s = np.asarray(sf.quantiles, dtype=float), np.asarray(sf.probabilities, dtype=float)
    low = np.asarray(band.low.probabilities, dtype=float)
    high = np.asarray(band.high.probabilities, dtype=float)
    low = np.where(np.isnan(low), s, low)
    high = np.where(np.isnan(high), 1.0, high)
    return KaplanMeier(
        n,
        events,
        _first_at_most_half(t, s),
        (_first_at_most_half(t, low), _first_at_most_half(t, high)),
        confidence,
    )


def median_ratio(a: KaplanMeier, b: KaplanMeier, a_last_time: float, b_last_time: float) -> MedianRatio:
    """B's KM median over A's, with the interval from their CIs; `a_last_time` and `b_last_time` are each
    sample's largest time (the bound used where that side's median is not reached)."""
    if a.median is None and b.median is None:
        return MedianRatio(None, "estimate", (None, None))
    if b.median is None:
        assert a.median is not None
        return MedianRatio(b_last_time / a.median, "at least", (b_last_time / a.median, None))
    if a.median is None:
        return MedianRatio(b.median / a_last_time, "at most", (None, b.median / a_last_time))
    (a_lo, a_hi), (b_lo, b_hi) = a.ci, b.ci
    if a_hi is None:  # A's CI unbounded above: B's lower end over infinity
        low: float | None = 0.0
    else:
        low = None if b_lo is None or a_hi <= 0 else b_lo / a_hi
    high = None if b_hi is None or a_lo is None or a_lo <= 0 else b_hi / a_lo
    return MedianRatio(b.median / a.median, "estimate", (low, high))


def _first_at_most_half(t: Any, curve: Any) -> float | None:
    """The smallest t where the (non-increasing, right-continuous) curve is ≤ 0.5; None when it never is."""
    for x, y in zip(t, curve, strict=True):
        if y <= 0.5 + _TOL:
            return float(x)
    return None


def logrank(
    times_x: Sequence[float],
    censored_x: Sequence[bool],
    times_y: Sequence[float],
    censored_y: Sequence[bool],
) -> LogRank:
    """The two-sided log-rank test of sample x against sample y (definitions: the module's docstring)."""
    from scipy import stats

    x, y = _sample(times_x, censored_x), _sample(times_y, censored_y)
    events = sum(1 for c in censored_x if not c) + sum(1 for c in censored_y if not c)
    if not len(times_x) or not len(times_y) or events == 0:
        return LogRank(None, None)
    with warnings.catch_warnings(), _quiet_numpy():
        warnings.simplefilter("ignore", RuntimeWarning)
        res = stats.logrank(x, y)
    z, p = float(res.statistic), float(res.pvalue)
    if not (math.isfinite(z) and math.isfinite(p)):
        return LogRank(None, None)
    return LogRank(z, p)


def _quiet_numpy() -> Any:
    import numpy as np

    return np.errstate(divide="ignore", invalid="ignore")


def iqm(values: Sequence[float]) -> float | None:
    """The interquartile mean (25 % trimmed mean); None for no values."""
    from scipy import stats

    return float(stats.trim_mean(list(values), 0.25)) if len(values) else None


def iqm_estimate(
    values: Sequence[float],
    resamples: int = BOOTSTRAP_RESAMPLES,
    confidence: float = CONFIDENCE,
    seed: int = BOOTSTRAP_SEED,
) -> Estimate:
    """The IQM of one task's runs with its percentile bootstrap CI."""
    return iqm_stratified([values], resamples, confidence, seed)


def iqm_stratified(
    tasks: Sequence[Sequence[float]],
    resamples: int = BOOTSTRAP_RESAMPLES,
    confidence: float = CONFIDENCE,
    seed: int = BOOTSTRAP_SEED,
) -> Estimate:
    """The IQM of all tasks' runs pooled, with the stratified bootstrap CI (resampled within each task)."""
    import numpy as np
    from scipy import stats

    strata = [np.asarray(v, dtype=float) for v in tasks if len(v)]
    if not strata:
        return Estimate(None, (None, None), confidence, resamples)
    value = iqm(np.concatenate(strata).tolist())
    rng = np.random.default_rng(seed)
    drawn = np.concatenate([v[rng.integers(0, len(v), size=(resamples, len(v)))] for v in strata], axis=1)
    boot = stats.trim_mean(drawn, 0.25, axis=1)
    return Estimate(value, _percentile_ci(boot, confidence), confidence, resamples)


def probability_of_improvement(
    x: Sequence[float],
    y: Sequence[float],
    resamples: int = BOOTSTRAP_RESAMPLES,
    confidence: float = CONFIDENCE,
    seed: int = BOOTSTRAP_SEED,
) -> Estimate:
    """P(X > Y) + ½ P(X = Y) of one task's runs, with its bootstrap CI."""
    return probability_of_improvement_stratified([x], [y], resamples, confidence, seed)


def probability_of_improvement_stratified(
    xs: Sequence[Sequence[float]],
    ys: Sequence[Sequence[float]],
    resamples: int = BOOTSTRAP_RESAMPLES,
    confidence: float = CONFIDENCE,
    seed: int = BOOTSTRAP_SEED,
) -> Estimate:
    """The mean over tasks of P(X > Y) + ½ P(X = Y) (`xs[i]`, `ys[i]`: task i's runs of X and of Y), with
    the stratified bootstrap CI; tasks where either side has no runs are left out."""
    import numpy as np

    if len(xs) != len(ys):
        raise ValueError(f"{len(xs)} tasks for X but {len(ys)} for Y")
    pairs = [
        (np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        for x, y in zip(xs, ys, strict=True)
        if len(x) and len(y)
    ]
    if not pairs:
        return Estimate(None, (None, None), confidence, resamples)
    value = float(np.mean([_improvement(x[None, :], y[None, :])[0] for x, y in pairs]))
    rng = np.random.default_rng(seed)
    boot = np.zeros(resamples)
    for x, y in pairs:
        bx = x[rng.integers(0, len(x), size=(resamples, len(x)))]
        by = y[rng.integers(0, len(y), size=(resamples, len(y)))]
        boot += _improvement(bx, by)
    boot /= len(pairs)
    return Estimate(value, _percentile_ci(boot, confidence), confidence, resamples)


def _improvement(x: Any, y: Any) -> Any:
    """Per row: the fraction of (x, y) pairs with x > y, ties counting ½ (U / (n·m))."""
    gt = (x[:, :, None] > y[:, None, :]).mean(axis=(1, 2))
    eq = (x[:, :, None] == y[:, None, :]).mean(axis=(1, 2))
    return gt + 0.5 * eq


def _percentile_ci(boot: Any, confidence: float) -> Interval:
    import numpy as np

    tail = 100.0 * (1.0 - confidence) / 2.0
    low, high = np.percentile(boot, [tail, 100.0 - tail])
    return float(low), float(high)


def reached_curve(
    times: Sequence[float], censored: Sequence[bool], until: float | None = None
) -> SurvivalCurve:
    """1 − S(t) as steps from (0, 0): one point per distinct time a run reached the threshold, and a last
    point at `until` (default: the largest time) holding the final fraction."""
    from scipy import stats

    n = len(times)
    end = float(until if until is not None else max(times, default=0.0))
    xs, ys = [0.0], [0.0]
    if n and any(not c for c in censored):
        cdf = stats.ecdf(_sample(times, censored)).cdf
        for x, y in zip(cdf.quantiles, cdf.probabilities, strict=True):
            if y > ys[-1]:
                xs.append(float(x))
                ys.append(float(y))
    else:
        _sample(times, censored)
    if end > xs[-1]:
        xs.append(end)
        ys.append(ys[-1])
    return SurvivalCurve(tuple(xs), tuple(ys), n)
