"""agcl.bench.survival: Kaplan–Meier medians and their CI, the log-rank test, IQM and the probability of
improvement with their bootstrap CIs, and the survival curve's points, on samples checked by hand."""

from __future__ import annotations

import math

import pytest

from agcl.bench.survival import (
    BOOTSTRAP_RESAMPLES,
    KaplanMeier,
    iqm,
    iqm_estimate,
    iqm_stratified,
    kaplan_meier,
    logrank,
    median_ratio,
    probability_of_improvement,
    probability_of_improvement_stratified,
    reached_curve,
)

Z95 = 1.959963984540054


def _loglog_band(s: float, greenwood: float) -> tuple[float, float]:
    """The pointwise 95 % log-log band of S at one time, from Greenwood's sum Σ d/(n(n − d))."""
    theta = math.log(-math.log(s))
    se = math.sqrt(greenwood) / abs(math.log(s))
    return math.exp(-math.exp(theta + Z95 * se)), math.exp(-math.exp(theta - Z95 * se))


def test_km_median_and_its_log_log_ci_on_a_sample_worked_by_hand():
    # Ten runs, one censored: 100, 200, 300, 400+, 500, 600, 700, 800, 900, 1000.
    #   t     n at risk  d  S(t)                       Greenwood Σ d/(n(n-d))
    #   100   10         1  0.9                        1/90                     = 0.011111
    #   200    9         1  0.8                        + 1/72                   = 0.025000
    #   300    8         1  0.7                        + 1/56                   = 0.042857
    #   400+   (censored: 7 at risk before it, 6 after)
    #   500    6         1  0.7 · 5/6 = 0.583333       + 1/30                   = 0.076190
    #   600    5         1  0.583333 · 4/5 = 0.466667  + 1/20                   = 0.126190
    #   700    4         1  0.35                       + 1/12                   = 0.209524
    #   800    3         1  0.233333                   + 1/6                    = 0.376190
    #   900    2         1  0.116667                   + 1/2                    = 0.876190
    #   1000   1         1  0
    # Median: the first S ≤ 0.5 is 0.466667 at 600.
    # Band on the log(-log S) scale: θ = ln(-ln S), se = √G / |ln S|, edges exp(-exp(θ ± 1.96 se)).
    #   at 100: θ = ln 0.105361 = -2.250367, se = 0.105409 / 0.105361 = 1.000462,
    #           lower edge = exp(-exp(-2.250367 + 1.960870)) = exp(-0.748641) = 0.4730 ≤ 0.5 → CI lower 100.
    #   at 800: θ = ln 1.455287 = 0.375207, se = 0.613343 / 1.455287 = 0.421458,
    #           upper edge = exp(-exp(0.375207 - 0.826042)) = exp(-0.637087) = 0.5288 > 0.5;
    #   at 900: θ = ln 2.148434 = 0.764736, se = 0.936050 / 2.148434 = 0.435688,
    #           upper edge = exp(-exp(0.764736 - 0.853932)) = exp(-0.914667) = 0.4006 ≤ 0.5 → CI upper 900.
    assert _loglog_band(0.9, 1 / 90)[0] == pytest.approx(0.4730, abs=1e-4)
    assert _loglog_band(0.7 * 5 / 6 * 4 / 5 * 3 / 4 * 2 / 3, 0.376190)[1] == pytest.approx(0.5288, abs=1e-4)
    assert _loglog_band(0.7 * 5 / 6 * 4 / 5 * 3 / 4 * 2 / 3 * 1 / 2, 0.876190)[1] == pytest.approx(
        0.4006, abs=1e-4
    )
    times = [100, 200, 300, 400, 500, 600, 700, 800, 900, 1000]
    censored = [t == 400 for t in times]
    km = kaplan_meier(times, censored)
    assert (km.n, km.events) == (10, 9)
    assert km.median == 600
    assert km.ci == (100, 900)


def test_km_median_where_s_is_exactly_one_half():
    # 1..10, no censoring: S(t) = (10 - t)/10, so S(5) = 0.5 exactly (the median is 5, not 6). Greenwood's
    # sum telescopes: Σ_{n=10-t+1}^{10} 1/(n(n-1)) = 1/(10-t) - 1/10; at t = 8: 1/2 - 1/10 = 0.4, upper
    # edge 0.4747 ≤ 0.5; at t = 7: 1/3 - 1/10 = 0.2333, upper edge 0.5779 > 0.5 → CI [1, 8].
    assert _loglog_band(0.2, 0.4)[1] == pytest.approx(0.4747, abs=1e-4)
    assert _loglog_band(0.3, 1 / 3 - 1 / 10)[1] > 0.5
    km = kaplan_meier(list(range(1, 11)), [False] * 10)
    assert km.median == 5 and km.ci == (1, 8)


FREIREICH_6MP_TEXT = "6,6,6,6+,7,9+,10,10+,11+,13,16,17+,19+,20+,22,23,25+,32+,32+,34+,35+"  # + censored
FREIREICH_6MP = [int(v.rstrip("+")) for v in FREIREICH_6MP_TEXT.split(",")]
FREIREICH_6MP_CENSORED = [v.endswith("+") for v in FREIREICH_6MP_TEXT.split(",")]
FREIREICH_PLACEBO = [1, 1, 2, 2, 3, 4, 4, 5, 5, 8, 8, 8, 8, 11, 11, 12, 12, 15, 17, 22, 23]


def test_freireich_leukaemia_data():
    """Freireich et al. (1963), remission times in weeks: 6-MP against placebo (none censored)."""
    assert sum(FREIREICH_6MP_CENSORED) == 12  # 9 relapses among 21
    mp = kaplan_meier(FREIREICH_6MP, FREIREICH_6MP_CENSORED)
    placebo = kaplan_meier(FREIREICH_PLACEBO, [False] * 21)
    assert (mp.events, placebo.events) == (9, 21)
    assert mp.median == 23 and placebo.median == 8
    assert mp.ci[1] is None  # 6-MP's upper band edge never gets to 0.5
    assert placebo.ci[0] <= 8 <= placebo.ci[1]
    test = logrank(FREIREICH_6MP, FREIREICH_6MP_CENSORED, FREIREICH_PLACEBO, [False] * 21)
    assert test.chi2 == pytest.approx(16.79, abs=0.01)
    assert test.p == pytest.approx(4.17e-5, rel=1e-3)
    assert test.statistic < 0  # 6-MP has fewer relapses than expected: it "reaches" later
    reverse = logrank(FREIREICH_PLACEBO, [False] * 21, FREIREICH_6MP, FREIREICH_6MP_CENSORED)
    assert reverse.statistic == pytest.approx(-test.statistic) and reverse.p == pytest.approx(test.p)


def test_km_on_all_censored_all_reached_one_seed_and_empty_samples():
    none = kaplan_meier([5000, 5000, 5000], [True, True, True])
    assert (none.events, none.median, none.ci) == (0, None, (None, None))
    single = kaplan_meier([700], [False])
    assert (single.median, single.ci) == (700, (700, None))  # one seed: no bound above
    single_censored = kaplan_meier([5000], [True])
    assert (single_censored.median, single_censored.ci) == (None, (None, None))
    both = kaplan_meier([300, 500], [False, False])
    assert both.median == 300 and both.ci == (300, None)
    empty = kaplan_meier([], [])
    assert (empty.n, empty.median, empty.ci) == (0, None, (None, None))
    few = kaplan_meier([100, 5000, 5000, 5000], [False, True, True, True])  # 1 of 4: S stays 0.75
    assert few.median is None
    with pytest.raises(ValueError, match="censoring flags"):
        kaplan_meier([1, 2], [False])


def test_logrank_is_none_where_undefined():
    assert logrank([5000, 5000], [True, True], [5000], [True]).p is None  # no events at all
    assert logrank([], [], [10], [False]).p is None
    assert logrank([10, 10], [False, False], [10, 10], [False, False]).p is None  # V = 0
    one_each = logrank([10], [False], [20], [False])
    assert one_each.p is not None and one_each.statistic > 0  # the first reached sooner
    faster = logrank([100, 120, 140, 160], [False] * 4, [5000] * 4, [True] * 4)
    assert faster.statistic > 0 and faster.p < 0.05


def test_iqm_of_known_samples():
    assert iqm([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]) == pytest.approx(0.45)  # mean of 0.3..0.6
    assert iqm([0, 1, 2, 3, 100]) == pytest.approx(2.0)  # ⌊5/4⌋ = 1 cut from each end
    assert iqm([0.7]) == 0.7 and iqm([]) is None
    est = iqm_estimate([0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])
    assert est.value == pytest.approx(iqm([0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]))
    assert est.ci[0] < est.value < est.ci[1] and est.resamples == BOOTSTRAP_RESAMPLES
    assert iqm_estimate([0.4]).ci == (0.4, 0.4)
    assert iqm_estimate([]).value is None and iqm_estimate([]).ci == (None, None)


def test_the_bootstrap_is_deterministic_and_seeded():
    sample = [0.05, 0.9, 0.3, 0.75, 0.5, 0.1, 0.6, 0.95, 0.4, 0.2]
    assert iqm_estimate(sample) == iqm_estimate(sample)
    assert iqm_estimate(sample).ci != iqm_estimate(sample, seed=1).ci
    x, y = sample, [v * 0.8 for v in sample]
    assert probability_of_improvement(x, y) == probability_of_improvement(x, y)


def test_the_stratified_bootstrap_resamples_within_each_task():
    # Each task's runs are all equal, so resampling within a task changes nothing: a point CI. Resampling
    # the pooled runs would mix 0s and 1s and give a wide one.
    est = iqm_stratified([[0.0] * 4, [1.0] * 4])
    assert est.value == pytest.approx(0.5) and est.ci == (pytest.approx(0.5), pytest.approx(0.5))
    pooled = iqm_estimate([0.0] * 4 + [1.0] * 4)
    assert pooled.ci[0] < 0.5 < pooled.ci[1]
    poi = probability_of_improvement_stratified([[1.0, 1.0], [0.5, 0.5]], [[0.0, 0.0], [0.5, 0.5]])
    assert poi.value == pytest.approx(0.75) and poi.ci == (pytest.approx(0.75), pytest.approx(0.75))


def test_probability_of_improvement_of_known_samples():
    from scipy.stats import mannwhitneyu

    assert probability_of_improvement([0.8, 0.9, 1.0], [0.1, 0.2]).value == 1.0  # disjoint
    assert probability_of_improvement([0.1, 0.2], [0.8, 0.9, 1.0]).value == 0.0
    same = probability_of_improvement([0.5] * 3, [0.5] * 4)
    assert same.value == 0.5 and same.ci == (0.5, 0.5)
    x, y = [0.1, 0.9, 0.5], [0.5, 0.2]
    # pairs: 0.1 beats neither; 0.9 beats both; 0.5 ties 0.5 (½) and beats 0.2: 3.5 of 6
    assert probability_of_improvement(x, y).value == pytest.approx(3.5 / 6)
    assert probability_of_improvement(x, y).value == pytest.approx(mannwhitneyu(x, y).statistic / 6)
    lo, hi = probability_of_improvement(x, y).ci
    assert 0.0 <= lo <= 3.5 / 6 <= hi <= 1.0
    assert probability_of_improvement([], [0.5]).value is None


def test_reached_curve_is_one_minus_km():
    curve = reached_curve([100, 200, 300, 400], [False, True, False, False], until=1000)
    # S: 3/4 after 100; 200 censored; 3/4 · 1/2 after 300; 0 after 400 → reached 1/4, 5/8, 1
    assert curve.x == (0, 100, 300, 400, 1000)
    assert curve.fraction == (0, 0.25, pytest.approx(0.625), 1.0, 1.0)
    assert curve.n == 4
    flat = reached_curve([5000, 5000], [True, True], until=5000)
    assert (flat.x, flat.fraction) == ((0, 5000), (0, 0))
    assert reached_curve([], [], until=10).fraction == (0, 0)


@pytest.mark.parametrize(
    ("a", "b", "expected"),
    [
        # both medians reached: B/A, and the interval [B low / A high, B high / A low]
        (
            KaplanMeier(10, 10, 100.0, (80.0, 125.0)),
            KaplanMeier(10, 8, 300.0, (200.0, 600.0)),
            (3.0, "estimate", (1.6, 7.5)),
        ),
        # A's CI unbounded above puts the interval's lower end at 0; B's unbounded above, its upper end at ∞
        (
            KaplanMeier(10, 10, 100.0, (80.0, None)),
            KaplanMeier(10, 6, 300.0, (200.0, None)),
            (3.0, "estimate", (0.0, None)),
        ),
        # B's median not reached: at least B's last time (600) over A's median
        (
            KaplanMeier(10, 10, 100.0, (80.0, 125.0)),
            KaplanMeier(10, 2, None, (None, None)),
            (6.0, "at least", (6.0, None)),
        ),
        # A's median not reached: at most B's median over A's last time (400)
        (
            KaplanMeier(10, 2, None, (None, None)),
            KaplanMeier(10, 10, 100.0, (80.0, 125.0)),
            (0.25, "at most", (None, 0.25)),
        ),
        # neither reached: undefined
        (
            KaplanMeier(10, 2, None, (None, None)),
            KaplanMeier(10, 1, None, (None, None)),
            (None, "estimate", (None, None)),
        ),
    ],
)
def test_the_median_ratio_and_its_interval(a, b, expected):
    value, bound, ci = expected
    r = median_ratio(a, b, a_last_time=400.0, b_last_time=600.0)
    assert r.bound == bound
    assert r.value == (None if value is None else pytest.approx(value))
    assert r.ci == tuple(None if x is None else pytest.approx(x) for x in ci)
