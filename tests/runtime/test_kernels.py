"""runtime.kernels: the counts and weights of a run do not depend on the caller's kernel environment.

Each run is a fresh `agcl run` process (the settings act at library start-up, so only a new process can
show them). A run under the machine's own kernels with ATen's default (non-vectorised) path is the control:
it must differ, or the comparison could not fail.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from runtime import kernels
from runtime.results_io import load_results
from tests.runtime.compiled import write_plan_with_options

OPTIONS = {"learning_starts": 200, "batch_size": 32, "hidden": "32,32", "num_envs": 8}
CALLER_ENVIRONMENTS = {
    "none": {},
    "aten-default": {"ATEN_CPU_CAPABILITY": "default"},
    "mkl-compatible": {"MKL_CBWR": "COMPATIBLE"},
    "both": {"ATEN_CPU_CAPABILITY": "default", "MKL_CBWR": "COMPATIBLE"},
}
pytestmark = pytest.mark.skipif(kernels.mode() != "avx2", reason="pinning needs an x86-64 CPU with AVX2")


def _agcl_run(plan: Path, out: Path, env: dict[str, str], *args: str) -> None:
    """One `agcl run` process, the pinned variables and AGCL_KERNELS replaced by `env`."""
    base = {k: v for k, v in os.environ.items() if k not in kernels.PINNED and k != kernels.MODE_VARIABLE}
    subprocess.run(
        [sys.executable, "-m", "agcl.cli", "run", str(plan), "--out", str(out), "--seed", "1", *args],
        env={**base, **env},
        check=True,
        capture_output=True,
        timeout=900,
    )


def _fingerprint_of_run(plan: Path, out: Path, env: dict[str, str]) -> tuple[str, dict]:
    """(hash of the run's curves and trained weights, results.json's kernels) of one scratch run."""
    _agcl_run(plan, out, env, "--budget", "2500", "--scratch")
    import torch

    state = torch.load(out / "checkpoints" / "target.pt", weights_only=False)["network"]["weights"]
    digest = hashlib.sha256((out / "curves.csv").read_bytes())
    for name in sorted(state):
        digest.update(name.encode() + state[name].numpy().tobytes())
    results = json.loads((out / "results.json").read_text())
    return digest.hexdigest(), results["platform"]["kernels"]


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory) -> Path:
    return write_plan_with_options("tree_and_rock", tmp_path_factory.mktemp("plan") / "plan.json", OPTIONS)


def test_the_same_weights_and_counts_whatever_the_caller_sets(plan_file, tmp_path):
    runs = {
        name: _fingerprint_of_run(plan_file, tmp_path / name, env)
        for name, env in CALLER_ENVIRONMENTS.items()
    }
    digests = {name: digest for name, (digest, _) in runs.items()}
    assert len(set(digests.values())) == 1, digests
    for _, used in runs.values():
        assert used["mode"] == "avx2" and used["pinned"] is True
        assert used["torch_cpu_capability"] == "AVX2" and used["torch_threads"] == 1
    assert len({used["fingerprint"] for _, used in runs.values()}) == 1
    # the control: the machine's own kernels on ATen's default path round otherwise, and the test sees it
    native, used = _fingerprint_of_run(
        plan_file, tmp_path / "native", {kernels.MODE_VARIABLE: "native", "ATEN_CPU_CAPABILITY": "default"}
    )
    assert used["mode"] == "native" and used["pinned"] is False and used["torch_cpu_capability"] == "DEFAULT"
    assert native != digests["none"]
    assert used["fingerprint"] != runs["none"][1]["fingerprint"]


def test_results_name_versions_platform_and_kernels(plan_file, tmp_path):
    _fingerprint_of_run(plan_file, tmp_path / "run", {})
    platform = load_results(tmp_path / "run" / "results.json").platform
    versions = dict(platform.versions)
    import numpy
    import torch

    assert versions["torch"] == torch.__version__ and versions["numpy"] == numpy.__version__
    assert dict(platform.kernels.env) == kernels.PINNED
    assert "avx2" in platform.cpu_flags and platform.machine in ("x86_64", "AMD64")


def test_native_mode_and_a_cpu_without_avx2_leave_the_environment_alone(monkeypatch):
    monkeypatch.setenv(kernels.MODE_VARIABLE, "native")
    assert kernels.pinned_env() == {}
    monkeypatch.delenv(kernels.MODE_VARIABLE)
    assert kernels.pinned_env() == kernels.PINNED
    monkeypatch.setattr(kernels, "cpu_flags", lambda: frozenset({"sse4_2", "avx"}))
    assert kernels.mode() == "native" and kernels.pinned_env() == {}


def _measured(out: Path) -> tuple[str, list]:
    """curves.csv and results.json's tasks without their wall times (what a run measured)."""
    tasks = json.loads((out / "results.json").read_text())["tasks"]
    return (out / "curves.csv").read_text(), [
        {k: v for k, v in t.items() if not k.endswith("wall_time_s")} for t in tasks
    ]


@pytest.mark.parametrize("executor", ["local", "ray"])
def test_every_executor_counts_alike_under_any_caller_environment(plan_file, tmp_path, executor):
    """A curriculum in one process with the caller's kernels untouched, against the process pool or Ray
    with both of the caller's variables set: the same curves and task results."""
    if executor == "ray":
        pytest.importorskip("ray")
    _agcl_run(plan_file, tmp_path / "one", {}, "--budget", "4000", "--workers", "1")
    _agcl_run(
        plan_file,
        tmp_path / executor,
        CALLER_ENVIRONMENTS["both"],
        *("--budget", "4000", "--workers", "2", "--executor", executor),
    )
    assert _measured(tmp_path / executor) == _measured(tmp_path / "one")
