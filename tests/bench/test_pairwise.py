"""bench/pairwise.py: every pair of methods of a bench directory, KM medians and log-rank p."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _write(d: Path, method: str, times: list[int], budget: int = 1000) -> None:
    for seed, t in enumerate(times):
        run = d / "runs" / "t" / method / f"seed-{seed}"
        run.mkdir(parents=True)
        result = {"time_to_threshold": min(t, budget), "reached": t < budget}
        (run / "result.json").write_text(json.dumps({"task": "t", "method": method, "result": result}))


def _cells(d: Path, a: str, b: str) -> list[str]:
    """The cells of pairwise.py's row for methods a and b."""
    out = subprocess.run(
        [sys.executable, str(ROOT / "bench" / "pairwise.py"), str(d)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    (row,) = [line for line in out.splitlines() if line.startswith(f"| {a} | {b} ")]
    return [c.strip() for c in row.strip("|").split("|")]


def test_every_pair_with_its_km_medians_and_logrank(tmp_path):
    _write(tmp_path, "fast", [100, 110, 120, 130, 140])
    _write(tmp_path, "slow", [500, 600, 700, 2000, 3000])  # two censored at the budget
    cells = _cells(tmp_path, "fast", "slow")
    assert cells[2:4] == ["120 (5/5)", "700 (3/5)"]
    assert cells[4].startswith("5.83× [")  # 700 / 120
    assert float(cells[5]) < 0.01  # every fast run reached before any slow one


def test_the_ratio_is_a_lower_bound_where_b_never_reaches_half(tmp_path):
    _write(tmp_path, "fast", [100, 110, 120, 130, 140])
    _write(tmp_path, "never", [5000, 5000, 5000], budget=1000)  # all censored at 1000
    cells = _cells(tmp_path, "fast", "never")
    assert cells[3:5] == ["not reached (0/3)", "≥ 8.33×"]  # 1000 / 120
