"""`agcl run` end to end on a compiled example: results (the shipped schema and the strict reader on a real
results.json), exit codes, disk full, kill + resume, pool, Ray."""

from __future__ import annotations

import errno
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import runtime.dqn
import runtime.executor
from agcl.cli import main
from agcl_dsl import __version__
from agcl_dsl.clitools import EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_USER, MissingDependency
from agcl_dsl.diagnostics import AgclError, UserError
from runtime.results_io import ResultsError, load_results, results_text
from runtime.results_schema import validate_schema
from tests.runtime.compiled import write_plan_with_options

BUDGET = "6000"
OPTIONS = {"learning_starts": 300, "batch_size": 32, "hidden": "16,16", "num_envs": 8}


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory) -> Path:
    """tree_and_rock compiled, with small training options written into the plan the compiler produced."""
    return write_plan_with_options("tree_and_rock", tmp_path_factory.mktemp("plan") / "plan.json", OPTIONS)


def _run(plan: Path, out: Path, *extra: str, workers: str = "1") -> int:
    return main(
        ["run", str(plan), "--out", str(out), "--budget", BUDGET, "--seed", "2", "--workers", workers, *extra]
    )


def _resume(plan: Path, out: Path) -> int:
    """As the interrupt message says: the seed and budget come from DIR/run.json."""
    return main(["run", str(plan), "--resume", str(out), "--workers", "1"])


def _numbers(doc: dict) -> list[dict]:
    return [{k: v for k, v in t.items() if not k.endswith("wall_time_s")} for t in doc["tasks"]]


@pytest.fixture(scope="module")
def reference_file(plan_file, tmp_path_factory) -> Path:
    """results.json of a tiny run (read, never changed, by the tests)."""
    out = tmp_path_factory.mktemp("reference")
    assert _run(plan_file, out) == 0
    return out / "results.json"


@pytest.fixture(scope="module")
def reference(reference_file) -> dict:
    return json.loads(reference_file.read_text())


def test_results_validate_and_count_the_curriculum(reference, plan_file, tmp_path):
    validate_schema(reference)  # the shipped schema, as the package holds it
    sources = [t for t in reference["tasks"] if not t["is_target"]]
    target = reference["target"]
    assert sources, "the compiled graph curriculum has source tasks"
    assert reference["curriculum_interactions"] == sum(t["interactions"] for t in sources)
    if target["censored"]:
        assert target["time_to_threshold"] == reference["total_interactions"]
    else:
        assert target["time_to_threshold"] < reference["total_interactions"]


def test_every_task_says_why_it_stopped_and_what_became_of_its_network(reference, capsys):
    tasks = {t["vertex_id"]: t for t in reference["tasks"]}
    for t in tasks.values():
        assert (t["stop_reason"] == "threshold") == t["reached_threshold"]
        assert t["stop_reason"] in ("threshold", "plateau", "budget")
        for use in t["sources"]:  # dropped exactly when it missed its threshold and learned next to nothing
            src = tasks[use["vertex_id"]]
            floor = reference["dqn"]["failed_source_floor"]
            assert use["dropped"] == (not src["reached_threshold"] and src["final_success"] < floor)
            assert tasks[use["vertex_id"]]["handoff"] == ("dropped" if use["dropped"] else "transferred")
        kept = [u for u in t["sources"] if not u["dropped"]]
        assert t["init"] == ("scratch" if not kept else "distilled" if len(kept) > 1 else "transfer")
    assert tasks["target"]["handoff"] is None


def test_the_strict_reader_reads_a_run_back_to_its_bytes(reference_file, capsys):
    from rich.console import Console

    from runtime.results import summary_table

    results = load_results(reference_file)
    assert results_text(results) == reference_file.read_text()
    assert results.tasks[-1].is_target and results.tasks[-1].handoff is None
    Console(width=200).print(summary_table(results))
    header = capsys.readouterr().out
    assert "stop" in header and "handed on" in header


def test_the_summary_is_printed_whole_where_stdout_is_not_a_terminal(
    plan_file, tmp_path, capsys, monkeypatch
):
    """In a log file or CI (here: pytest's capture) rich would fit the table to 80 columns, "inter…"."""
    monkeypatch.delenv("COLUMNS", raising=False)
    assert main(["run", str(plan_file), "--out", str(tmp_path), "--budget", "2000", "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "…" not in out, out
    lines = out.splitlines()
    header = next(line for line in lines if "task" in line and "stage" in line)
    for name in ("interactions", "episodes", "success", "stop", "start", "handed on", "time (s)"):
        assert name in header, out
    doc = json.loads((tmp_path / "results.json").read_text())
    for task in doc["tasks"]:
        row = next(line for line in lines if line.startswith(f"│ {task['vertex_id']} "))
        assert task["stop_reason"] in row and task["init"] in row and (task["handoff"] or "—") in row, out
    assert max(len(line) for line in lines) > 80


def _set(doc: dict, path: tuple, value: object) -> dict:
    *parents, last = path
    inner = doc
    for key in parents:
        inner = inner[key]
    if value is KeyError:
        del inner[last]
    else:
        inner[last] = value
    return doc


@pytest.mark.parametrize(
    ("path", "value", "where"),
    [
        (("tasks", 0, "interactions"), 2.5, "$.tasks[0].interactions"),
        (("tasks", 0, "final_success"), float("nan"), "$.tasks[0].final_success"),
        (("tasks", 0, "final_success"), 1.5, "$.tasks[0].final_success"),
        (("tasks", 0, "handoff"), "kept", "$.tasks[0].handoff"),
        (("tasks", 0, "sources"), {}, "$.tasks[0].sources"),
        (("target", "censored"), KeyError, "$.target"),
        (("dqn", "momentum"), 0.9, "$.dqn"),
        (("dqn", "hidden"), ["16"], "$.dqn.hidden[0]"),
        (("run", "workers"), 0, "$.run.workers"),
        (("run", "executor"), "slurm", "$.run.executor"),
        (("stages",), [["target", 3]], "$.stages[0][1]"),
        (("schema",), "agcl-results/2", "$.schema"),
    ],
    ids=lambda x: x if isinstance(x, str) and x.startswith("$") else None,
)
def test_a_corrupted_results_json_is_refused_at_its_path(
    reference, reference_file, tmp_path, path, value, where
):
    doc = _set(json.loads(reference_file.read_text()), path, value)
    bad = tmp_path / "results.json"
    bad.write_text(json.dumps(doc))  # a NaN is written as Python's json writes it: NaN
    with pytest.raises(ResultsError) as info:
        load_results(bad)
    assert info.value.code == "E304" and info.value.path == where
    assert str(info.value).startswith(f"{bad}: {where}: ")
    with pytest.raises(ResultsError) as schema:  # the shipped schema refuses it at the same place
        validate_schema(doc)
    assert schema.value.path == where


def test_the_reader_holds_the_dqn_settings_to_their_ranges(reference_file, tmp_path):
    """Beyond the schema's types: DQNConfig's own checks (its __post_init__) run on reading too."""
    doc = json.loads(reference_file.read_text())
    doc["dqn"]["gamma"] = 5.0
    bad = tmp_path / "results.json"
    bad.write_text(json.dumps(doc))
    with pytest.raises(ResultsError, match=r"\$\.dqn: training option gamma must lie in"):
        load_results(bad)


def test_outputs_are_written(plan_file, tmp_path):
    assert _run(plan_file, tmp_path) == 0
    assert (tmp_path / "learning_curve.png").read_bytes()[:4] == b"\x89PNG"
    header = (tmp_path / "curves.csv").read_text().splitlines()[0]
    assert header.startswith("vertex,stage,interactions,global_interactions")


def test_scratch_trains_the_target_alone(plan_file, tmp_path):
    assert _run(plan_file, tmp_path, "--scratch") == 0
    doc = json.loads((tmp_path / "results.json").read_text())
    assert [t["vertex_id"] for t in doc["tasks"]] == ["target"]
    assert doc["curriculum_interactions"] == 0 and doc["plan"]["kind"] == "scratch"


@pytest.mark.parametrize(
    "corrupt",
    [
        lambda d: "{ not json",
        lambda d: json.dumps({k: v for k, v in d.items() if k != "training"}),
        lambda d: json.dumps({**d, "environment": {**d["environment"], "id": "agcl/NoSuchEnv-v9"}}),
        lambda d: json.dumps(
            {
                **d,
                "curriculum": {
                    **d["curriculum"],
                    "edges": d["curriculum"]["edges"]
                    + [
                        {
                            **d["curriculum"]["edges"][0],
                            "src": "target",
                            "dst": d["curriculum"]["edges"][0]["src"],
                        }
                    ],
                },
            }
        ),
    ],
    ids=["not-json", "schema", "unknown-env", "cycle"],
)
def test_bad_plans_exit_2_and_write_nothing(corrupt, plan_file, tmp_path, capsys, request):
    bad = tmp_path / "bad.json"
    bad.write_text(corrupt(json.loads(plan_file.read_text())))
    out = tmp_path / "out"
    assert _run(bad, out) == EXIT_USER
    assert not out.exists()
    err = capsys.readouterr().err
    code = {"not-json": "E202", "schema": "E203", "unknown-env": "E211", "cycle": "E203"}[
        request.node.callspec.id
    ]
    assert err.startswith(f"error[{code}]: {bad}: ") and "Traceback" not in err
    assert err.count("error[") == 1 and "1 error" not in err


def test_every_user_error_is_a_user_error_root_subclass():
    from agcl.bench.runner import BenchError
    from agcl_dsl.plan import PlanError
    from runtime.checkpoints import CurriculumError
    from runtime.dqn import TrainingOptionError
    from runtime.envs.errors import EnvironmentConfigError, UnknownEnvironment
    from runtime.results_io import ResultsError

    for cls in (
        AgclError,
        PlanError,
        EnvironmentConfigError,
        UnknownEnvironment,
        CurriculumError,
        TrainingOptionError,
        BenchError,
        MissingDependency,
        ResultsError,
    ):
        assert issubclass(cls, UserError), cls
    codes = {
        c.default_code
        for c in (
            PlanError,
            EnvironmentConfigError,
            UnknownEnvironment,
            CurriculumError,
            TrainingOptionError,
            BenchError,
            MissingDependency,
            ResultsError,
        )
    }
    assert len(codes) == 8  # one code per kind of mistake
    assert UnknownEnvironment("agcl/X-v0").path == "$.environment.id"


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and capsys.readouterr().out.strip() == f"agcl {__version__}"


def test_a_bad_training_option_is_the_users_with_its_path(tmp_path, capsys):
    plan = write_plan_with_options("tree_and_rock", tmp_path / "plan.json", {**OPTIONS, "lr": "fast"})
    assert _run(plan, tmp_path / "out") == EXIT_USER
    err = capsys.readouterr().err
    assert err.startswith(f"error[E213]: {plan}: $.training.options.lr: lr = 'fast' is not a float")
    assert not (tmp_path / "out").exists()


def test_a_bare_value_error_is_a_bug_not_a_user_error(plan_file, tmp_path, monkeypatch, capsys):
    def buggy(options):
        raise ValueError("a bug")

    monkeypatch.setattr(runtime.dqn.DQNConfig, "from_options", staticmethod(buggy))
    assert _run(plan_file, tmp_path / "out") == EXIT_INTERNAL
    err = capsys.readouterr().err
    assert "agcl: internal error (ValueError: a bug)" in err and "Traceback" not in err
    assert main(["--debug", "run", str(plan_file), "--out", str(tmp_path / "out")]) == EXIT_INTERNAL
    assert "Traceback" in capsys.readouterr().err


def test_ctrl_c_says_how_to_continue(plan_file, tmp_path, monkeypatch, capsys):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(runtime.executor, "execute", interrupted)
    assert _run(plan_file, tmp_path) == EXIT_INTERRUPTED
    assert f"continue with `agcl run {plan_file} --resume {tmp_path}`" in capsys.readouterr().err


def test_full_disk_stops_cleanly_and_resume_continues(plan_file, reference, tmp_path, monkeypatch, capsys):
    real = runtime.executor.save_checkpoint
    calls = []

    def failing_second_save(out_dir, outcome):
        calls.append(outcome.result.vertex_id)
        if len(calls) == 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        real(out_dir, outcome)

    monkeypatch.setattr(runtime.executor, "save_checkpoint", failing_second_save)
    assert _run(plan_file, tmp_path) == EXIT_INTERRUPTED
    (command,) = re.findall(r"continue with `(agcl run [^`]*)`", capsys.readouterr().err)
    assert command == f"agcl run {plan_file} --resume {tmp_path}"
    assert not (tmp_path / "results.json").exists()
    (first,) = [p for p in (tmp_path / "checkpoints").glob("*.pt")]
    before = (first.read_bytes(), first.stat().st_mtime_ns)
    monkeypatch.setattr(runtime.executor, "save_checkpoint", real)
    assert _resume(plan_file, tmp_path) == 0
    doc = json.loads((tmp_path / "results.json").read_text())
    assert doc["run"]["resumed"] == [calls[0]]
    assert (first.read_bytes(), first.stat().st_mtime_ns) == before  # not retrained, not rewritten
    assert _numbers(doc) == _numbers(reference)


def test_killed_run_resumes_to_the_same_results(plan_file, reference, tmp_path):
    cmd = [
        sys.executable,
        "-m",
        "agcl.cli",
        "run",
        str(plan_file),
        "--out",
        str(tmp_path),
        "--budget",
        BUDGET,
        "--seed",
        "2",
        "--workers",
        "1",
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while not list((tmp_path / "checkpoints").glob("*.pt")) and time.monotonic() < deadline:
        assert proc.poll() is None, "the run ended before it could be interrupted"
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (tmp_path / "results.json").exists()
    finished = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "checkpoints").glob("*.pt")}
    assert _resume(plan_file, tmp_path) == 0
    doc = json.loads((tmp_path / "results.json").read_text())
    assert len(doc["run"]["resumed"]) == len(finished) >= 1
    assert all((tmp_path / "checkpoints" / n).stat().st_mtime_ns == t for n, t in finished.items())
    assert _numbers(doc) == _numbers(reference)


def test_resume_refuses_a_different_seed(plan_file, reference, tmp_path, capsys):
    assert _run(plan_file, tmp_path) == 0
    capsys.readouterr()
    assert (
        main(["run", str(plan_file), "--resume", str(tmp_path), "--budget", BUDGET, "--seed", "3"])
        == EXIT_USER
    )
    err = capsys.readouterr().err
    assert err.startswith(f"error[E303]: {tmp_path}: holds a run with seed 2 (now 3)")
    assert main(["run", str(plan_file), "--resume", str(tmp_path), "--scratch"]) == EXIT_USER
    assert "scratch False (now True)" in capsys.readouterr().err
    assert main(["run", str(plan_file), "--resume", str(tmp_path / "nothing")]) == EXIT_USER
    err = capsys.readouterr().err
    assert err.startswith(f"error[E303]: {tmp_path / 'nothing'}: no run to resume")


def test_running_a_task_file_hints_to_compile_it_first(tmp_path, capsys):
    task = tmp_path / "task.agcl"
    task.write_text((Path(__file__).parents[2] / "examples" / "tree_and_rock.agcl").read_text())
    assert main(["run", str(task), "--out", str(tmp_path / "out")]) == EXIT_USER
    err = capsys.readouterr().err
    assert err.startswith(f"error[E202]: {task}: not JSON")
    assert (
        f"`agclc compile {task} -o {tmp_path / 'task.json'}`, then `agcl run {tmp_path / 'task.json'}" in err
    )


def test_process_pool_gives_the_same_numbers(plan_file, reference, tmp_path):
    assert _run(plan_file, tmp_path, workers="2") == 0
    assert _numbers(json.loads((tmp_path / "results.json").read_text())) == _numbers(reference)


def test_ray_executor_gives_the_same_numbers(plan_file, reference, tmp_path):
    pytest.importorskip("ray")
    assert _run(plan_file, tmp_path, "--executor", "ray", workers="2") == 0
    assert _numbers(json.loads((tmp_path / "results.json").read_text())) == _numbers(reference)


TINY = Path(__file__).parent / "bench" / "tiny.toml"


@pytest.mark.parametrize(
    ("module", "argv", "option", "install"),
    [
        ("ray", ["run", "PLAN", "--out", "OUT", "--executor", "ray"], "--executor ray", "agcl[ray]"),
        ("ray", ["bench", str(TINY), "--out", "OUT", "--executor", "ray"], "--executor ray", "agcl[ray]"),
        (
            "tensorboard",
            ["run", "PLAN", "--out", "OUT", "--tensorboard"],
            "--tensorboard",
            "agcl[tensorboard]",
        ),
    ],
    ids=["run-ray", "bench-ray", "run-tensorboard"],
)
def test_a_missing_optional_package_exits_2_before_anything_runs(
    module, argv, option, install, plan_file, tmp_path, monkeypatch, capsys
):
    monkeypatch.setitem(sys.modules, module, None)  # `import module` raises ImportError, find_spec finds none
    out = tmp_path / "out"
    argv = [{"PLAN": str(plan_file), "OUT": str(out)}.get(a, a) for a in argv]
    assert main(argv) == EXIT_USER
    err = capsys.readouterr().err
    assert err.startswith(f"error[E302]: {option}: needs the {module} package, which is not installed")
    assert install in err and "Traceback" not in err
    assert not out.exists()
