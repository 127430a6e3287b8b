"""agcl.bench.report on hand-made results: the KM and IQM columns, the choice of the best methods, the
log-rank verdicts, the all-tasks aggregate, results.json's fields and survival.png."""

from __future__ import annotations

import dataclasses
import json

import pytest

from agcl.bench.report import (
    Run,
    aggregate,
    best,
    compare,
    comparison_line,
    method_stats,
    plot_survival,
    ratio_text,
    results_document,
    table_markdown,
    write_report,
)
from agcl.bench.survival import MedianRatio
from runtime.baselines import MethodResult

BUDGET = 5000


def _result(method: str, seed: int, time: int | None, final: float = 0.5, cpu: float = 2.0) -> MethodResult:
    """A run that reached the threshold at `time`, or (None) one censored at the budget."""
    reached = time is not None
    spent = time if reached else BUDGET
    return MethodResult(
        method=method,
        seed=seed,
        budget=BUDGET,
        reached=reached,
        time_to_threshold=spent,
        source_interactions=0,
        target_interactions=spent,
        final_success=final,
        curve=((0, 0.0), (spent, final)),
        wall_time_s=1.0,
        cpu_time_s=cpu,
    )


def _runs(task: str, method: str, times: list[int | None], finals: list[float] | None = None) -> list[Run]:
    finals = finals or [0.5] * len(times)
    pairs = enumerate(zip(times, finals, strict=True))
    return [Run(task, _result(method, s, t, f, cpu=1.0 + s)) for s, (t, f) in pairs]


def _rows(table: str) -> dict[str, str]:
    return {line.split("|")[1].strip(): line for line in table.splitlines() if line.startswith("| ")}


def _strict(doc: dict) -> dict:
    def refuse(name: str) -> None:
        raise AssertionError(f"non-strict JSON constant {name}")

    return json.loads(json.dumps(doc, allow_nan=False), parse_constant=refuse)


def test_all_censored_all_reached_and_one_seed_cells():
    runs = [
        *_runs("t", "scratch", [None, None, None]),  # never reached: median not reached, CI unbounded
        *_runs("t", "agcl-graph", [400, 600, 800]),  # all reached
        *_runs("t", "agcl-sequence", [700]),  # one seed
    ]
    stats = {s.method: s for s in method_stats(runs)}
    assert (stats["scratch"].km_median, stats["scratch"].km_ci) == (None, (None, None))
    assert stats["agcl-graph"].km_median == 600 and stats["agcl-graph"].km_ci[0] == 400
    assert (stats["agcl-sequence"].km_median, stats["agcl-sequence"].km_ci) == (700, (700, None))
    assert stats["agcl-sequence"].iqm == 0.5 and stats["agcl-sequence"].iqm_ci == (0.5, 0.5)
    (c,) = compare(list(stats.values()))
    assert (c.agcl, c.other) == ("agcl-graph", "scratch")
    assert c.logrank_p is not None and c.logrank_z > 0
    table = table_markdown(list(stats.values()), [c], {"t": {"budget": BUDGET}})
    rows = _rows(table)
    assert "| 0/3 | not reached [∞–∞] | 5,000*, 5,000*, 5,000* |" in rows["scratch"]
    assert "| 1/1 | 700 [700–∞] | 700 |" in rows["agcl-sequence"]
    doc = _strict(results_document({}, runs, list(stats.values()), [c]))
    summary = {s["method"]: s for s in doc["summary"]}
    assert summary["scratch"]["km_median"] is None and summary["scratch"]["km_ci"] == [None, None]
    assert summary["agcl-sequence"]["km_ci"] == [700, None]


def test_no_run_reached_on_either_side():
    runs = [*_runs("t", "scratch", [None, None]), *_runs("t", "agcl-graph", [None, None])]
    (c,) = compare(method_stats(runs))
    assert c.logrank_p is None and c.logrank_z is None
    assert c.verdict == "no log-rank test (no run reached the threshold)"
    assert c.welch_t is None  # no variance
    assert "KM median not reached" in comparison_line(c)


def test_an_insignificant_difference_says_so_with_the_log_rank_p():
    runs = [*_runs("t", "scratch", [400, 900, 600, 700]), *_runs("t", "agcl-graph", [500, 800, 650, None])]
    (c,) = compare(method_stats(runs))
    assert c.logrank_p is not None and c.logrank_p >= 0.05
    assert c.verdict == f"no significant difference (log-rank p = {c.logrank_p:.3g})"
    line = comparison_line(c)
    assert line.index("log-rank p") < line.index("Welch")  # the primary test first


def test_the_ratio_text_prints_each_end_of_its_interval():
    assert ratio_text(MedianRatio(1.99, "estimate", (0.0, None))) == "1.99× [0–∞]"  # A's CI unbounded above
    assert ratio_text(MedianRatio(2.5, "estimate", (1.25, 7.5))) == "2.5× [1.25–7.5]"
    assert ratio_text(MedianRatio(2.5, "estimate", (None, 7.5))) == "2.5× [?–7.5]"  # B's lower end unknown


@pytest.mark.parametrize(
    ("mine", "other", "text", "bound"),
    [
        ([200, 240, 260, 300], [400, 600, 800, 1000], "2.5×", "estimate"),  # KM medians 600 over 240
        (
            [200, 240, 260, 300],
            [None] * 4,
            "≥ 20.8×",
            "at least",
        ),  # its last time (the budget, 5000) over 240
        ([None] * 4, [400, 600, 800, 1000], "≤ 0.12×", "at most"),  # 600 over the AGCL side's last time
    ],
)
def test_the_comparison_states_the_ratio_of_the_km_medians(mine, other, text, bound):
    runs = [*_runs("t", "scratch", other), *_runs("t", "agcl-graph", mine)]
    (c,) = compare(method_stats(runs))
    assert f"scratch's over agcl-graph's: {text}" in comparison_line(c)
    doc = _strict(results_document({}, runs, method_stats(runs), [c]))
    assert doc["comparisons"][0]["ratio"]["bound"] == bound


def test_best_is_the_lowest_km_median_then_more_reached_then_mean_then_name():
    runs = [
        # lower mean (censored runs at their bound would favour it) but a higher KM median
        *_runs("t", "agcl-paper", [600, 600, 600, 600]),
        *_runs("t", "agcl-graph", [100, 500, 5000, None]),
        # the same KM median as agcl-sequence below, fewer seeds reached
        *_runs("t", "gsrs", [200, 300, None, None]),
        *_runs("t", "scratch", [200, 300, 4000, None]),
        *_runs("t", "qrm", [200, 300, 4000, None]),  # ties scratch on everything: the name decides
        *_runs("t", "agcl-sequence", [None, None, None, None]),
    ]
    stats = method_stats(runs)
    by = {s.method: s for s in stats}
    assert by["agcl-graph"].km_median == 500 and by["agcl-paper"].km_median == 600
    assert by["agcl-graph"].mean > by["agcl-paper"].mean
    assert best([by["agcl-graph"], by["agcl-paper"], by["agcl-sequence"]]).method == "agcl-graph"
    assert by["gsrs"].km_median == by["scratch"].km_median == 300
    assert best([by["gsrs"], by["scratch"]]).method == "scratch"  # 3 reached against 2
    assert best([by["scratch"], by["qrm"]]).method == "qrm"
    assert best([by["agcl-sequence"], by["agcl-paper"]]).method == "agcl-paper"  # not reached is last
    (c,) = compare(stats)
    assert (c.agcl, c.other) == ("agcl-graph", "qrm")


def test_probability_of_improvement_and_cpu_times_in_the_cell():
    runs = [
        *_runs("t", "agcl-graph", [100, 200, 300], finals=[0.9, 0.8, 1.0]),
        *_runs("t", "scratch", [1000, 2000, 3000], finals=[0.1, 0.2, 0.3]),
    ]
    stats = method_stats(runs)
    by = {s.method: s for s in stats}
    assert by["agcl-graph"].cpu_time_s == pytest.approx(2.0)  # seeds 0, 1, 2: 1 + s CPU seconds
    assert by["agcl-graph"].cell_cpu_time_s == pytest.approx(6.0)
    assert by["agcl-graph"].iqm == pytest.approx(0.9)
    assert by["agcl-graph"].iqm_ci == method_stats(runs)[0].iqm_ci  # the bootstrap is seeded
    (c,) = compare(stats)
    assert c.improvement == 1.0 and c.improvement_ci == (1.0, 1.0)  # disjoint final successes
    assert "P(agcl-graph final success > scratch) = 1.00 [1.00–1.00]" in comparison_line(c)
    rows = _rows(table_markdown(stats, [c], {}))
    assert rows["agcl-graph"].endswith("| 0.90 [0.80–1.00] | 2.0 | 6.0 |")


def test_results_document_carries_the_new_fields():
    runs = [*_runs("t", "agcl-graph", [100, 200, 300]), *_runs("t", "scratch", [1000, None, 3000])]
    stats = method_stats(runs)
    doc = _strict(results_document({}, runs, stats, compare(stats)))
    assert doc["schema"] == "agcl-bench/2"
    for row in doc["summary"]:
        for key in ("km_median", "km_ci", "iqm", "iqm_ci", "cpu_time_s", "cell_cpu_time_s", "mean", "median"):
            assert key in row, key
    (c,) = doc["comparisons"]
    for key in ("logrank_p", "logrank_z", "improvement", "improvement_ci", "welch_t", "welch_p", "verdict"):
        assert key in c, key
    assert c["verdict"].endswith(f"(log-rank p = {c['logrank_p']:.3g})")
    assert {r["cpu_time_s"] for r in doc["runs"]} == {1.0, 2.0, 3.0}
    assert doc["aggregate"] == []  # one task


def test_several_tasks_are_aggregated_with_the_stratified_bootstrap():
    runs = [
        *_runs("a", "agcl-graph", [100, 200], finals=[1.0, 1.0]),
        *_runs("a", "scratch", [300, 400], finals=[0.0, 0.0]),
        *_runs("b", "agcl-graph", [100, 200], finals=[0.0, 0.0]),
        *_runs("b", "scratch", [300, 400], finals=[0.0, 0.0]),
    ]
    stats = method_stats(runs)
    (graph, scratch) = aggregate(stats)
    assert (graph.method, graph.tasks, graph.runs) == ("agcl-graph", 2, 4)
    # each task's seeds agree, so resampling within a task changes nothing: a point CI at the pooled IQM
    assert graph.iqm == pytest.approx(0.5) and graph.iqm_ci == (pytest.approx(0.5), pytest.approx(0.5))
    assert scratch.iqm == 0.0
    table = table_markdown(stats, compare(stats), {})
    assert "## all tasks" in table and "| agcl-graph | 2 | 4 | 0.50 [0.50–0.50] |" in table
    doc = _strict(results_document({}, runs, stats, compare(stats)))
    assert [a["method"] for a in doc["aggregate"]] == ["agcl-graph", "scratch"]


def test_write_report_draws_the_survival_curves(tmp_path):
    runs = [*_runs("t", "agcl-graph", [100, 200, None]), *_runs("t", "scratch", [None, None, None])]
    png = plot_survival(runs, {"t": {"budget": BUDGET}})
    assert png.startswith(b"\x89PNG")
    table, comparisons = write_report(tmp_path, {}, runs, {"t": {"budget": BUDGET}})
    assert {p.name for p in tmp_path.iterdir()} >= {"results.json", "table.md", "curves.png", "survival.png"}
    assert (tmp_path / "table.md").read_text() == table and len(comparisons) == 1


def test_the_table_says_which_commit_and_kernels_its_runs_trained_with():
    from agcl.bench.report import provenance

    runs = [
        Run("t", _result("scratch", 0, 100, 1.0), source_commit="e9b3d7269833", kernels="47a97c83b5b9b1ac"),
        Run("t", _result("scratch", 1, 100, 1.0), source_commit="e9b3d7269833", kernels="47a97c83b5b9b1ac"),
        Run("t", _result("gsrs", 0, 100, 1.0)),
    ]
    origin = provenance(runs)["t"]
    assert "trained at e9b3d72, kernels 47a97c83b5b9b1ac (2 runs)" in origin
    assert "trained at an unrecorded commit, kernels unrecorded (1 runs)" in origin
    stats = method_stats(runs)
    assert origin in table_markdown(stats, compare(stats), {}, provenance(runs))


def test_the_table_says_where_a_curriculum_target_started_from_scratch():
    """Runs whose details record `target_start` = "scratch" (every source dropped) are counted and said;
    a cell whose targets all used their sources, or that records nothing (scratch, GSRS), says nothing."""
    starts = ["scratch", "transferred", "scratch"]
    graph = [
        Run(r.task, dataclasses.replace(r.result, details={"target_start": start}))
        for r, start in zip(_runs("t", "agcl-graph", [300, 400, None]), starts, strict=True)
    ]
    kept = [
        Run(r.task, dataclasses.replace(r.result, details={"target_start": "transferred"}))
        for r in _runs("t", "agcl-sequence", [300, 400, 500])
    ]
    runs = [*graph, *kept, *_runs("t", "scratch", [200, 600, None])]
    stats = method_stats(runs)
    table = table_markdown(stats, compare(stats), {"t": {"budget": BUDGET}})
    said = [line for line in table.splitlines() if "started from scratch" in line]
    assert said == [
        "agcl-graph: the target started from scratch on 2 of 3 seeds (every source it transfers from missed "
        "its threshold and was dropped), so those runs are a scratch target after the cost of their sources"
    ]
