"""bench/cost_model_holdout.py: each task is predicted by a model fitted without any of its runs."""

from __future__ import annotations

import copy
import hashlib
import json
import math
from pathlib import Path

import pytest

from bench.cost_model_holdout import holdout, main, mixture
from solver.calibrate import fit_runs, predicted_total, read_runs
from solver.total_cost import LogNormal
from tests.solver.test_calibrate import PLAN, _bench_result


def _write(root: Path, task: str, side: int, scale: float, scratch_ok: bool = True) -> Path:
    """A bench folder of one task: its plan's target on a side × side world, every cost × scale."""
    plan_doc = copy.deepcopy(PLAN)
    plan_doc["curriculum"]["vertices"][2]["initial"]["world_size.width"] = float(side)
    plan_doc["curriculum"]["vertices"][2]["initial"]["world_size.height"] = float(side)
    plan = root / "plans" / task / "graph-smooth.json"
    plan.parent.mkdir(parents=True)
    plan.write_text(json.dumps(plan_doc), encoding="utf-8")
    sha = hashlib.sha256(plan.read_bytes()).hexdigest()
    for seed in range(4):
        f = scale * (1.0 + 0.2 * seed)
        n1, n2, tgt = round(2000 * f), round(8000 * f), round(10000 * f)
        runs = {
            "agcl-graph": ({"n1": (n1, True), "n2": (n2, True), "target": (tgt, True)}, n1 + n2 + tgt, True),
            "scratch": ({"target": (round(40000 * f), scratch_ok)}, round(40000 * f), scratch_ok),
            "gsrs": ({"target": (round(30000 * f), True)}, round(30000 * f), True),
        }
        for method, (tasks, total, ok) in runs.items():
            doc = _bench_result(method, seed, sha, tasks, total, ok)
            doc["task"], doc["plan"] = task, f"plans/{task}/graph-smooth.json"
            d = root / "runs" / task / method / f"seed-{seed}"
            d.mkdir(parents=True)
            (d / "result.json").write_text(json.dumps(doc), encoding="utf-8")
    return root


@pytest.fixture
def folders(tmp_path):
    return [
        _write(tmp_path / "a", "small", 10, 1.0),
        _write(tmp_path / "b", "mid", 14, 2.5),
        _write(tmp_path / "c", "large", 18, 7.0),
    ]


def test_the_held_out_task_is_never_in_its_fit(folders):
    runs = read_runs(folders).runs
    cells = holdout(runs)
    assert {(c.task, c.method) for c in cells} == {
        (t, m) for t in ("small", "mid", "large") for m in ("agcl-graph", "gsrs", "scratch")
    }
    everything = fit_runs(runs)
    for c in cells:
        assert c.task not in c.fit_tasks
        assert set(c.fit_tasks) == {"small", "mid", "large"} - {c.task}
        # the prediction is the one of the model fitted on the other tasks' runs alone ...
        others = fit_runs([r for r in runs if r.task != c.task])
        shape = next(r.shape for r in runs if (r.task, r.method) == (c.task, c.method))
        want = predicted_total(others, c.method, shape)
        assert want is not None and c.predicted is not None
        assert (c.predicted.mu, c.predicted.sd) == pytest.approx((want.mu, want.sd))
        # ... which is not the model that saw the held-out runs
        seen = predicted_total(everything, c.method, shape)
        assert seen is not None and abs(seen.mu - c.predicted.mu) > 1e-3


def test_measured_medians_censoring_and_the_printed_table(tmp_path, capsys):
    a = _write(tmp_path / "a", "small", 10, 1.0)
    b = _write(tmp_path / "b", "mid", 14, 2.5)
    c = _write(tmp_path / "c", "large", 18, 7.0, scratch_ok=False)  # no scratch run reaches its threshold
    cells = {(x.task, x.method): x for x in holdout(read_runs([a, b, c]).runs)}
    small = cells[("small", "scratch")]
    assert small.km_median == 48000  # of 40,000 · (1, 1.2, 1.4, 1.6): the lower middle
    assert small.mean_reached == pytest.approx(40000 * 1.3)
    assert small.log_error == pytest.approx(small.predicted.mu - math.log(48000))
    large = cells[("large", "scratch")]
    assert large.km_median is None and large.reached == 0 and large.log_error is None
    assert large.most_spent == 40000 * 7 * 1.6 and large.predicted is not None
    assert main([str(a), str(b), str(c)]) == 0
    out = capsys.readouterr().out
    assert "| large | scratch | 0/4 | > 448,000 (not reached by half) |" in out
    assert "RMS log error over 8 cells with a KM median and a prediction" in out
    assert "left out: large/scratch (KM median not reached)" in out


def test_a_mixture_of_predictions_keeps_the_log_mean_and_variance():
    m = mixture([LogNormal(1.0, 0.3), LogNormal(2.0, 0.4)])
    assert m.mu == pytest.approx(1.5)
    assert m.sd == pytest.approx(math.sqrt((0.09 + 0.16) / 2 + 0.25))
