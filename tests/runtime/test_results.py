"""Output files of a run: written atomically with the mode a plain `open(path, "w")` gives; strict JSON."""

from __future__ import annotations

import math
import os

import pytest

from runtime.executor import atomic_torch_save
from runtime.results import atomic_write_text, write_all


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


def test_a_non_finite_number_in_the_results_is_refused_before_anything_is_written(tmp_path):
    with pytest.raises(ValueError, match="not JSON compliant"):
        write_all(tmp_path, {"tasks": [{"final_success": math.nan}]}, (), {})
    assert list(tmp_path.iterdir()) == []  # results.json is strict JSON or absent
