"""Output files of a run: written atomically with the mode a plain `open(path, "w")` gives; strict JSON; the
results document held to its models' types and bounds before anything is written."""

from __future__ import annotations

import dataclasses
import math
import os

import pytest

from agcl_dsl.typedjson import ShapeError
from runtime.bookkeeping import CurvePoint
from runtime.checkpoints import atomic_torch_save
from runtime.dqn import DQNConfig
from runtime.results import atomic_write_text, build_results, learning_curve_figure, write_all
from runtime.results_model import Results, RunInfo
from runtime.train import SourceUse, TaskOutcome, TaskResult
from tests.runtime.compiled import compiled_plan

ORDER = (("target",),)


def _results(**target: object) -> tuple[Results, dict[str, TaskOutcome]]:
    """The results of a scratch run whose one task's result is given (no training: a made-up result)."""
    result = TaskResult(
        **{
            "vertex_id": "target",
            "is_target": True,
            "interactions": 800,
            "episodes": 12,
            "updates": 250,
            "wall_time_s": 0.5,
            "final_success": 0.25,
            "final_return": 3.0,
            "reached_threshold": False,
            "threshold_interactions": None,
            "budget": 800,
            "seed": 7,
            "transferred": False,
            "distilled": False,
            "curve": (),
            **target,
        }
    )
    outcomes = {"target": TaskOutcome(result, {})}
    run = RunInfo(seed=0, budget=800, scratch=True, executor="local", workers=1, resumed=())
    plan = compiled_plan("tree_and_rock")
    return build_results(plan, "0" * 64, ORDER, outcomes, run, DQNConfig(), 1.0), outcomes


def test_results_and_checkpoints_get_the_umask_mode(tmp_path):
    old = os.umask(0o027)
    try:
        atomic_write_text(tmp_path / "made" / "results.json", "{}\n")
        atomic_torch_save({"x": 1}, tmp_path / "checkpoints" / "n1.pt")
    finally:
        os.umask(old)
    assert (tmp_path / "made" / "results.json").stat().st_mode & 0o777 == 0o640
    assert (tmp_path / "checkpoints" / "n1.pt").stat().st_mode & 0o777 == 0o640
    assert sorted(p.name for p in (tmp_path / "checkpoints").iterdir()) == ["n1.pt"]  # no temporary left


def test_a_censored_scratch_run_counts_all_it_spent():
    results, _ = _results()
    assert results.plan.kind == "scratch" and results.curriculum_interactions == 0
    assert results.target.censored and results.target.time_to_threshold == 800 == results.total_interactions
    reached, _ = _results(reached_threshold=True, threshold_interactions=600, stop_reason="threshold")
    assert not reached.target.censored and reached.target.time_to_threshold == 600


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("final_success", math.nan, "not a finite number"),
        ("final_success", 1.5, "greater than the maximum 1"),
        ("interactions", -1, "less than the minimum 0"),
        ("init", "warm", "expected one of"),
    ],
)
def test_a_value_the_models_refuse_is_a_bug_raised_with_its_path(field, value, message):
    with pytest.raises(ShapeError, match=message) as info:
        _results(**{field: value})
    assert isinstance(info.value, ValueError)  # agcl run: exit 70, not a user error
    assert info.value.path == f"$.tasks[0].{field}"


def test_a_non_finite_number_in_the_results_is_refused_before_anything_is_written(tmp_path):
    results, outcomes = _results()
    broken = dataclasses.replace(results, wall_time_s=math.inf)  # past build_results' check
    with pytest.raises(ValueError, match="not JSON compliant"):
        write_all(tmp_path, broken, ORDER, outcomes)
    assert list(tmp_path.iterdir()) == []  # results.json is strict JSON or absent


def _task(vertex_id: str, **fields: object) -> TaskOutcome:
    """A made-up result of 600 interactions with a three-point curve."""
    curve = tuple(CurvePoint(i, i // 50, i / 1200, 0.0, 0.1) for i in (0, 300, 600))
    kept = {"threshold_interactions": None, "reached_threshold": False, "is_target": False, **fields}
    result = TaskResult(
        vertex_id=vertex_id,
        interactions=600,
        episodes=12,
        updates=150,
        wall_time_s=0.5,
        final_success=0.5,
        final_return=1.0,
        budget=1000,
        seed=3,
        transferred=False,
        distilled=False,
        curve=curve,
        **kept,
    )
    return TaskOutcome(result, {})


def test_the_learning_curve_has_one_labelled_line_per_task_with_its_stop_and_handoff():
    """Every source in the upper panel, labelled with its id, its stop reason and what became of its network,
    its last point marked by that; the target alone below."""
    uses = (SourceUse("n1", 0.5, 1.0, False), SourceUse("n2", 0.5, 0.0, True))
    outcomes = {
        "n1": _task("n1", stop_reason="threshold", reached_threshold=True, threshold_interactions=600),
        "n2": _task("n2", stop_reason="plateau"),
        "target": _task("target", is_target=True, sources=uses),
    }
    run = RunInfo(seed=0, budget=1800, scratch=False, executor="local", workers=1, resumed=())
    order = (("n1", "n2"), ("target",))
    results = build_results(compiled_plan("tree_and_rock"), "0" * 64, order, outcomes, run, DQNConfig(), 1.0)
    sources, target = learning_curve_figure(results, outcomes).axes
    labels = {"n1": "n1: threshold, handed on", "n2": "n2: plateau, dropped", "target": "target (graph)"}
    drawn = [line.get_label() for line in (*sources.get_lines(), *target.get_lines())]
    assert {task: drawn.count(label) for task, label in labels.items()} == {"n1": 1, "n2": 1, "target": 1}
    assert not [
        label for label in drawn if label.startswith(("n", "target")) and label not in labels.values()
    ]
    assert [line.get_label() for line in target.get_lines()][0] == labels["target"]  # the target alone below
    n1, n2 = (
        next(line for line in sources.get_lines() if line.get_label() == labels[t]) for t in ("n1", "n2")
    )
    assert (n1.get_marker(), n2.get_marker()) == ("o", "X")  # handed on, dropped
    assert n2.get_markevery() == [2] and list(n2.get_xdata()) == [600, 900, 1200]  # its end; after n1
    assert {labels["n1"], labels["n2"]} <= {text.get_text() for text in sources.get_legend().get_texts()}


def test_a_scratch_run_draws_the_target_alone():
    results, outcomes = _results()
    (ax,) = learning_curve_figure(results, outcomes).axes
    assert [line.get_label() for line in ax.get_lines()][0] == "target (scratch)"
