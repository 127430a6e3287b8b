"""`agcl run --tensorboard`: one TensorBoard run per task whose scalars are the learning curves of
curves.csv; without the tensorboard package the option is a usage error before anything is written."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

import runtime.tensorboard
from agcl.cli import main
from agcl_dsl.clitools import EXIT_USER
from tests.runtime.compiled import write_plan_with_options

OPTIONS = {"learning_starts": 300, "batch_size": 32, "hidden": "16,16", "num_envs": 8, "log_every": 256}


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory) -> Path:
    return write_plan_with_options("tree_and_rock", tmp_path_factory.mktemp("plan") / "plan.json", OPTIONS)


def _run(plan: Path, out: Path) -> int:
    return main(["run", str(plan), "--out", str(out), "--budget", "4000", "--seed", "1", "--tensorboard"])


def test_scalars_are_the_learning_curves(plan_file, tmp_path):
    assert _run(plan_file, tmp_path) == 0
    rows = list(csv.DictReader((tmp_path / "curves.csv").open()))
    vertices = sorted({r["vertex"] for r in rows})
    assert sorted(p.name for p in (tmp_path / "tensorboard").iterdir()) == vertices
    assert len(vertices) > 1  # the curriculum's sources and the target
    for vid in vertices:
        events = EventAccumulator(str(tmp_path / "tensorboard" / vid))
        events.Reload()
        assert set(events.Tags()["scalars"]) == {"success", "mean_return", "epsilon"}
        want = [(int(r["global_interactions"]), float(r["success"])) for r in rows if r["vertex"] == vid]
        got = [(e.step, e.value) for e in events.Scalars("success")]
        assert [s for s, _ in got] == [s for s, _ in want]
        assert [v for _, v in got] == pytest.approx([v for _, v in want], abs=1e-4)
    assert not (tmp_path / ".tensorboard.partial").exists()


def test_without_the_package_it_is_a_usage_error(plan_file, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(runtime.tensorboard, "available", lambda: False)
    out = tmp_path / "run"
    assert _run(plan_file, out) == EXIT_USER
    assert "pip install 'agcl[tensorboard]'" in capsys.readouterr().err
    assert not out.exists()
