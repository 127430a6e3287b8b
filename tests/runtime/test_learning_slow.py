"""Slow (`make test-all`): the compiled pogo-stick graph curriculum and scratch learn the target within the
budgets the benchmarks measured, on one seed — a guard against regressions in learning, not a benchmark."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from agcl.cli import main
from tests.runtime.compiled import write_plan

pytestmark = pytest.mark.slow


@pytest.mark.parametrize(
    ("extra", "bound"), [((), 60_000), (("--scratch",), 150_000)], ids=["graph", "scratch"]
)
def test_pogo_stick_reaches_the_threshold(tmp_path: Path, extra: tuple[str, ...], bound: int) -> None:
    plan = write_plan("pogo_stick", tmp_path / "plan.json")
    out = tmp_path / "run"
    assert main(["run", str(plan), "--out", str(out), "--budget", "300000", "--seed", "0", *extra]) == 0
    target = json.loads((out / "results.json").read_text())["target"]
    assert not target["censored"]
    assert target["time_to_threshold"] <= bound
