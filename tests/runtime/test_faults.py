"""Faults leave nothing behind: a killed `agcl run` leaves no child processes, Ctrl-C gives one clean line, a
damaged checkpoint is retrained on resume, and a fresh run does not leave an old run's results beside it."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

import runtime.executor
from agcl.cli import main
from agcl_dsl.clitools import EXIT_INTERRUPTED
from tests.runtime.compiled import write_plan_with_options

OPTIONS = {"learning_starts": 300, "batch_size": 32, "hidden": "16,16", "num_envs": 8}
ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc (Linux)")


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory) -> Path:
    return write_plan_with_options("tree_and_rock", tmp_path_factory.mktemp("plan") / "plan.json", OPTIONS)


@pytest.fixture(scope="module")
def long_plan_file(tmp_path_factory) -> Path:
    """The pogo-stick plan: stages [n2 n3] [n4 n5] [n6] [n7] [target], so after the second pool stage the
    workers wait idle through three in-process tasks (tree_and_rock's last two can finish within the moment a
    signal takes to arrive on an idle machine, and the run then exits 0)."""
    return write_plan_with_options("pogo_stick", tmp_path_factory.mktemp("plan") / "plan.json", OPTIONS)


def _stat(pid: int) -> tuple[str, int] | None:
    """(state, parent pid) from /proc, None once the process is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2 :].split()
    return fields[0], int(fields[1])


def _descendants(root: int) -> set[int]:
    parents = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and (st := _stat(int(entry.name))) is not None:
            parents[int(entry.name)] = st[1]
    found: set[int] = set()
    frontier = {root}
    while frontier:
        frontier = {pid for pid, ppid in parents.items() if ppid in frontier} - found
        found |= frontier
    return found


def _alive(pid: int) -> bool:
    st = _stat(pid)
    return st is not None and st[0] != "Z"  # a zombie has exited (whoever adopted it reaps it)


def _as_in_a_terminal() -> None:
    """SIGINT at its default, as a terminal's foreground job has it: a test run started in the background
    (`cmd &`, nohup) inherits SIGINT ignored, and Python then installs no KeyboardInterrupt handler."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start_pool_run(plan: Path, out: Path) -> tuple[subprocess.Popen, set[int]]:
    """`agcl run --workers 2` in its own session, once its pool (manager + 2 workers) is up."""
    cmd = [sys.executable, "-m", "agcl.cli", "run", str(plan), "--out", str(out), "--budget", "200000"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [*cmd, "--workers", "2"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env=env,
        start_new_session=True,
        preexec_fn=_as_in_a_terminal,
    )
    deadline = time.monotonic() + 120
    children: set[int] = set()
    while (
        len(children) < 3 and time.monotonic() < deadline
    ):  # manager and two workers (and a resource tracker)
        assert proc.poll() is None, proc.stderr.read().decode() if proc.stderr else ""
        time.sleep(0.2)
        children = {pid for pid in _descendants(proc.pid) if _alive(pid)}
    assert len(children) >= 3, "the process pool did not start"
    time.sleep(1.0)  # the workers have run their initializer
    return proc, children


def _gone_within(pids: set[int], seconds: float) -> set[int]:
    deadline = time.monotonic() + seconds
    while any(_alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    return {p for p in pids if _alive(p)}


def test_a_killed_run_leaves_no_child_processes(plan_file, tmp_path):
    proc, children = _start_pool_run(plan_file, tmp_path / "out")
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    left = _gone_within(children, 10.0)
    for pid in left:  # do not leave them to the next test
        os.kill(pid, signal.SIGKILL)
    assert not left, f"{len(left)} of {len(children)} child processes outlived the killed run"


def test_a_worker_whose_parent_died_while_it_started_ends_at_once():
    """The pool passes its own pid: a worker re-parented before its initializer ran (the parent was killed
    while the worker imported torch) exits there instead of watching its new parent."""
    code = "import time; from runtime.pool import worker_init; worker_init({}); time.sleep(1); print(1)"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    for parent, alive in ((os.getpid(), True), (os.getpid() + 1_000_000, False)):  # the true parent, another
        done = subprocess.run(
            [sys.executable, "-c", code.format(parent)], env=env, capture_output=True, text=True, timeout=120
        )
        assert "Traceback" not in done.stderr, done.stderr
        assert (done.returncode, done.stdout.strip()) == ((0, "1") if alive else (1, ""))


def test_ctrl_c_prints_one_line_and_ends_the_workers(long_plan_file, tmp_path):
    proc, children = _start_pool_run(long_plan_file, tmp_path / "out")
    pooled = [tmp_path / "out" / "checkpoints" / f"{v}.pt" for v in ("n2", "n3", "n4", "n5")]
    deadline = time.monotonic() + 240
    while not all(p.exists() for p in pooled) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert all(p.exists() for p in pooled), "the pool's stages did not finish"
    assert proc.poll() is None, "the run ended before it could be interrupted"
    # the pool's workers now wait idle while n6 trains in this process: where a SIGINT made them print
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal does: the whole process group
    _, err = proc.communicate(timeout=60)
    text = err.decode()
    assert proc.returncode == EXIT_INTERRUPTED, text
    assert "Traceback" not in text and "KeyboardInterrupt" not in text, text
    assert "agcl: interrupted; continue with `agcl run" in text
    assert not _gone_within(children, 10.0)


def _args(plan: Path, out: Path, *extra: str) -> list[str]:
    return ["run", str(plan), "--out", str(out), "--budget", "6000", "--seed", "2", "--workers", "1", *extra]


def _numbers(doc: dict) -> list[dict]:
    return [{k: v for k, v in t.items() if not k.endswith("wall_time_s")} for t in doc["tasks"]]


def test_a_damaged_checkpoint_is_reported_and_retrained(plan_file, tmp_path, capsys):
    assert main(_args(plan_file, tmp_path)) == 0
    reference = json.loads((tmp_path / "results.json").read_text())
    ckpt = tmp_path / "checkpoints"
    n1, n2, n3 = (ckpt / f"{v}.pt" for v in ("n1", "n2", "n3"))
    n1.write_bytes(n1.read_bytes()[: n1.stat().st_size // 2])  # truncated
    n2.write_bytes(os.urandom(4096))  # random bytes
    n3.write_bytes((ckpt / "target.pt").read_bytes())  # loads, but holds another task
    capsys.readouterr()
    assert main(["run", str(plan_file), "--resume", str(tmp_path), "--workers", "1"]) == 0
    err = capsys.readouterr().err
    for path in (n1, n2, n3):
        assert f"agcl: warning: checkpoint {path} is damaged" in err.replace("\n", ""), err
    doc = json.loads((tmp_path / "results.json").read_text())
    assert doc["run"]["resumed"] == ["target"]
    assert _numbers(doc) == _numbers(reference)  # retrained with the same seeds
    assert main(["run", str(plan_file), "--resume", str(tmp_path), "--workers", "1"]) == 0  # not a loop
    assert sorted(json.loads((tmp_path / "results.json").read_text())["run"]["resumed"]) == [
        "n1",
        "n2",
        "n3",
        "target",
    ]


def _weights_overwritten(path: Path) -> None:
    """A well-formed checkpoint of the same task whose every weight is 1e30."""
    saved = torch.load(path, weights_only=True)
    for weight in saved["network"]["weights"].values():
        weight.fill_(1e30)
    torch.save(saved, path)


def _two_bytes_flipped_in_a_replay_state(path: Path) -> None:
    """The checkpoint's bytes with two bytes of its first kept replay state inverted (it still loads)."""
    saved = torch.load(path, weights_only=True)
    first = saved["states"][0]
    data = path.read_bytes()
    at = data.index(first.numpy().tobytes())  # the tensor's storage, stored uncompressed
    path.write_bytes(data[:at] + bytes(b ^ 0xFF for b in data[at : at + 2]) + data[at + 2 :])
    assert not torch.equal(torch.load(path, weights_only=True)["states"][0], first)


def test_a_checkpoint_that_loads_but_is_not_what_was_written_is_retrained(plan_file, tmp_path, capsys):
    """Each checkpoint's sha256 is in run.json from when it was written: a resume retrains a task whose
    file hashes otherwise (or has no digest), with one warning naming the task and the file, and ends
    with the numbers of a clean run."""
    assert main(_args(plan_file, tmp_path)) == 0
    reference = json.loads((tmp_path / "results.json").read_text())
    digests = json.loads((tmp_path / "run.json").read_text()).get("checkpoint_sha256", {})
    ckpt = tmp_path / "checkpoints"
    n1, n2, n3 = (ckpt / f"{v}.pt" for v in ("n1", "n2", "n3"))
    clean = torch.load(n1, weights_only=True)["network"]["weights"]
    _weights_overwritten(n1)
    _two_bytes_flipped_in_a_replay_state(n2)
    manifest = json.loads((tmp_path / "run.json").read_text())
    manifest.get("checkpoint_sha256", {}).pop("n3", None)  # as if the file had been put there by hand
    (tmp_path / "run.json").write_text(json.dumps(manifest))
    capsys.readouterr()
    assert main(["run", str(plan_file), "--resume", str(tmp_path), "--workers", "1"]) == 0
    warnings = [line for line in capsys.readouterr().err.splitlines() if line.startswith("agcl: warning:")]
    assert warnings == [
        f"agcl: warning: checkpoint {n1} is damaged (its sha256 is not the one run.json recorded when it was "
        "written); task 'n1' is retrained",
        f"agcl: warning: checkpoint {n2} is damaged (its sha256 is not the one run.json recorded when it was "
        "written); task 'n2' is retrained",
        f"agcl: warning: checkpoint {n3} is not verified (run.json records no sha256 for it); task 'n3' is "
        "retrained",
    ]
    doc = json.loads((tmp_path / "results.json").read_text())
    assert doc["run"]["resumed"] == ["target"]
    assert _numbers(doc) == _numbers(reference)  # retrained with the same seeds
    retrained = torch.load(n1, weights_only=True)["network"]["weights"]
    assert all(torch.equal(retrained[k], w) for k, w in clean.items())
    recorded = json.loads((tmp_path / "run.json").read_text())["checkpoint_sha256"]
    assert sorted(recorded) == sorted(digests) == ["n1", "n2", "n3", "target"]
    assert recorded["target"] == digests["target"]  # resumed, not rewritten
    assert all(hashlib.sha256((ckpt / f"{v}.pt").read_bytes()).hexdigest() == d for v, d in recorded.items())


def test_a_fresh_run_removes_the_old_runs_results_first(plan_file, tmp_path, monkeypatch):
    assert main(_args(plan_file, tmp_path)) == 0
    old = ("results.json", "curves.csv", "learning_curve.png")
    assert all((tmp_path / name).exists() for name in old)

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(runtime.executor, "execute", interrupted)
    assert main(_args(plan_file, tmp_path, "--seed", "3")) == EXIT_INTERRUPTED
    assert json.loads((tmp_path / "run.json").read_text())["seed"] == 3
    assert not any((tmp_path / name).exists() for name in old)
    assert not list((tmp_path / "checkpoints").glob("*.pt"))
