"""bench/ladder_plot.py: medians per (method, rung) from a bench report or a bench directory's run files."""

from __future__ import annotations

import json
from pathlib import Path

from bench.ladder_plot import _report, main, points


def _run_file(root: Path, task: str, method: str, seed: int, interactions: int, reached: bool) -> None:
    path = root / "runs" / task / method / f"seed-{seed}" / "result.json"
    path.parent.mkdir(parents=True)
    result = {"method": method, "time_to_threshold": interactions, "reached": reached}
    path.write_text(json.dumps({"task": task, "method": method, "seed": seed, "result": result}))


def test_a_bench_directory_gives_the_same_points_as_its_report(tmp_path):
    rows = [("pogo_20", "scratch", 0, 600_000, False), ("pogo_20", "scratch", 1, 90_000, True)]
    rows += [("pogo_20", "scratch", 2, 50_000, True), ("pogo_chain", "scratch", 0, 7, True)]
    for row in rows:
        _run_file(tmp_path / "dir", *row)
    report = {
        "runs": [
            {"task": t, "method": m, "time_to_threshold": n, "censored": not ok} for t, m, _, n, ok in rows
        ]
    }
    (tmp_path / "results.json").write_text(json.dumps(report))
    from_dir = points([_report(tmp_path / "dir")], {})
    assert from_dir == points([_report(tmp_path / "results.json")], {})
    assert from_dir == {"scratch": [(20, 90_000, True, 3)]}  # the chain has no side; a censored run: hollow
    assert main([str(tmp_path / "dir"), "-o", str(tmp_path / "ladder.png")]) == 0
    assert (tmp_path / "ladder.png").stat().st_size > 0
