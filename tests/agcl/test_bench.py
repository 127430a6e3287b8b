"""`agcl bench`: the same settings for every method, resume, the table's censoring, exit codes, JSON."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import runtime.baselines
from agcl.bench.experiment import known_experiments, load_experiment
from agcl.bench.plans import PlanCheckError, build_jobs, source_path, training_key
from agcl.bench.report import (
    Run,
    compare,
    mean_curve,
    method_stats,
    results_document,
    table_markdown,
)
from agcl.bench.runner import BenchOptions, prepare
from agcl.cli import main
from agcl_dsl.clitools import EXIT_USER
from runtime.baselines import METHODS, MethodResult
from tests.agcl.bench import fake_methods

TINY = Path(__file__).resolve().parent / "bench" / "tiny.toml"
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
AGCL_METHODS = ("agcl-graph", "agcl-sequence", "agcl-paper", "scratch")


def _strict(text: str) -> dict:
    def refuse(name: str) -> None:
        raise AssertionError(f"non-strict JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def _toml(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "exp.toml"
    path.write_text(body.replace("EXAMPLES", str(EXAMPLES)))
    return path


# --- fairness: what the runner passes to the methods -------------------------------------------------------


def test_every_method_gets_the_same_env_dqn_seeds_and_budget(tmp_path, monkeypatch):
    for name in AGCL_METHODS:
        fake = runtime.baselines.Method(name, runs="tests.agcl.bench.fake_methods:record")
        monkeypatch.setitem(runtime.baselines.METHODS, name, fake)
    fake_methods.CALLS.clear()
    out = tmp_path / "out"
    argv = ["bench", str(TINY), "--workers", "1", "--seeds", "2", "--budget", "2500", "--set", "lr=0.002"]
    assert main([*argv, "--out", str(out)]) == 0
    calls = fake_methods.CALLS
    assert len(calls) == len(AGCL_METHODS) * 2
    by_method: dict[str, list[dict]] = {}
    for call in calls:
        method = Path(call["out_dir"]).parent.name
        by_method.setdefault(method, []).append(call)
    assert sorted(by_method) == sorted(AGCL_METHODS)
    first = calls[0]
    for call in calls:
        assert call["plan"].environment.id == first["plan"].environment.id
        assert call["plan"].environment.settings == first["plan"].environment.settings
        assert call["config"] == first["config"]
        assert call["settings"].budget == 2500
        assert call["settings"].workers == 1
    assert first["config"].hidden == (16, 16)  # the experiment's [dqn] options reached the method
    assert first["config"].lr == 0.002  # and --set
    for method, mine in by_method.items():
        assert sorted(c["settings"].seed for c in mine) == [0, 1], method
    kinds = {m: (c[0]["plan"].curriculum.kind, c[0]["plan"].curriculum.jump) for m, c in by_method.items()}
    assert kinds == {
        "agcl-graph": ("graph", "smooth"),
        "agcl-sequence": ("sequence", "smooth"),
        "agcl-paper": ("graph", "paper"),
        "scratch": ("graph", "smooth"),  # the plan as written
    }
    doc = _strict((out / "results.json").read_text())
    assert {r["method"] for r in doc["runs"]} == set(AGCL_METHODS)  # the registry's name, not the result's
    assert (out / "plans" / "tree_and_rock" / "sequence-smooth.json").is_file()


def test_job_list_per_task_budgets_and_per_run_noise_seeds(tmp_path):
    exp = load_experiment(
        str(
            _toml(
                tmp_path,
                'task = "EXAMPLES/pogo_noisy.agcl"\nmethods = ["agcl-graph", "scratch"]\nseeds = 2\n'
                'budget = 1000\nnoise_seed = "per-run"\n',
            )
        )
    )
    jobs = build_jobs(exp, exp.tasks, exp.methods, 2, None)
    assert [(j.method, j.seed, j.noise_seed) for j in jobs] == [
        ("agcl-graph", 0, 0),
        ("scratch", 0, 0),
        ("agcl-graph", 1, 1),
        ("scratch", 1, 1),
    ]
    assert jobs[0].plan == jobs[1].plan  # scratch runs on the plan as written
    assert jobs[0].plan.path != jobs[2].plan.path  # another noise draw per seed

    ladder = tmp_path / "ladder"
    ladder.mkdir()
    exp = load_experiment(
        str(
            _toml(
                ladder,
                'tasks = ["EXAMPLES/tree_and_rock.agcl",\n'
                '         {file = "EXAMPLES/tree_and_rock.agcl", name = "big", budget = 5000}]\n'
                'methods = ["scratch"]\nseeds = 1\nbudget = 1000\n',
            )
        )
    )
    jobs = build_jobs(exp, exp.tasks, exp.methods, 1, None)
    assert [(j.key, j.budget) for j in jobs] == [
        (("tree_and_rock", "scratch", 0), 1000),
        (("big", "scratch", 0), 5000),
    ]
    assert {j.budget for j in build_jobs(exp, exp.tasks, exp.methods, 1, 777)} == {777}


def test_plans_are_the_same_bytes_wherever_the_checkout_lies(tmp_path):
    shas = []
    for where in (tmp_path / "a", tmp_path / "b" / "moved" / "elsewhere"):
        examples = where / "examples"
        (examples / "experiments").mkdir(parents=True)
        for path in EXAMPLES.glob("*.agcl"):
            (examples / path.name).write_text(path.read_text())
        toml = examples / "experiments" / "exp.toml"
        toml.write_text(
            'task = "../tree_and_rock.agcl"\nmethods = ["agcl-graph", "agcl-sequence"]\nbudget = 1000\n'
        )
        exp = load_experiment(str(toml))
        jobs = build_jobs(exp, exp.tasks, exp.methods, 1, None)
        assert all(json.loads(j.plan.text)["source_file"] == "../tree_and_rock.agcl" for j in jobs)
        assert str(where) not in "".join(j.plan.text for j in jobs)
        shas.append([(j.key, j.plan.path, j.plan.sha256) for j in jobs])
    assert shas[0] == shas[1]  # the resume key does not depend on where the checkout is


def test_the_resume_key_ignores_how_the_curriculum_was_found_and_nothing_else():
    exp = load_experiment("gridworld")
    text = build_jobs(exp, exp.tasks[:1], ("agcl-graph",), 1, None)[0].plan.text
    plan = json.loads(text)
    other_backend = dict(plan, solver={**plan["solver"], "backend": "another/solver", "time_s": 9.5})
    assert training_key(json.dumps(other_backend)) == training_key(text)
    other_budget = dict(plan, training={**plan["training"], "budget": plan["training"]["budget"] + 1})
    assert training_key(json.dumps(other_budget)) != training_key(text)


@pytest.mark.parametrize("method", ["agcl-sequence", "scratch"])
def test_plans_compiled_in_process_are_the_command_s_bytes(tmp_path, method):
    """build_jobs compiles through the solver's API; its plan is byte for byte what `agclc compile` prints
    with the variant's flags and the `[dqn]` options as `--set` items, run in the experiment file's folder,
    and the options reach the plan as the compiler read them."""
    exp = _toml(
        tmp_path,
        f'task = "EXAMPLES/tree_and_rock.agcl"\nmethods = ["{method}"]\nbudget = 1000\n'
        '[dqn]\nlr = 0.0005\ndouble_dqn = false\nhidden = "32,32"\n',
    )
    experiment = load_experiment(str(exp))
    (job,) = build_jobs(experiment, experiment.tasks, experiment.methods, 1, None)
    flags = ["--kind", "sequence"] if method == "agcl-sequence" else []
    argv = [sys.executable, "-m", "solver.cli", "compile", source_path(experiment.tasks[0], experiment)]
    argv += ["--emit", "json", *flags, "--set=lr=0.0005", "--set=double_dqn=false", '--set=hidden="32,32"']
    root = Path(__file__).resolve().parents[2]
    env = {**os.environ, "PYTHONPATH": str(root)}
    done = subprocess.run(argv, capture_output=True, text=True, env=env, cwd=exp.parent)
    assert done.returncode == 0, done.stderr
    assert job.plan.text == done.stdout
    options = json.loads(job.plan.text)["training"]["options"]
    assert options["lr"] == 0.0005 and options["double_dqn"] is False and options["hidden"] == "32,32"


TREE = 'task = "EXAMPLES/tree_and_rock.agcl"\n'


def test_a_dqn_option_the_compiler_refuses_is_a_plan_check_error_with_its_hint(tmp_path):
    exp = load_experiment(
        str(_toml(tmp_path, f'{TREE}methods = ["agcl-graph"]\nbudget = 9\n[dqn]\nlr = -1\n'))
    )
    with pytest.raises(PlanCheckError, match=r"E027.*--set lr=-1.*'lr' must be greater than 0"):
        build_jobs(exp, exp.tasks, exp.methods, 1, None)
    exp = load_experiment(
        str(_toml(tmp_path, f'{TREE}methods = ["scratch"]\nbudget = 9\n[dqn]\ngama = 0.9\n'))
    )
    with pytest.raises(PlanCheckError, match=r"(?s)E019.*'gama'.*did you mean 'gamma'"):
        build_jobs(exp, exp.tasks, exp.methods, 1, None)


# --- resume ------------------------------------------------------------------------------------------------


def _bench(out: Path, *extra: str) -> int:
    return main(["bench", str(TINY), "--methods", "agcl-graph,scratch", "--out", str(out), *extra])


def test_resume_trains_nothing_and_gives_the_same_results(tmp_path, monkeypatch, capsys):
    out = tmp_path / "out"
    assert _bench(out, "--workers", "2") == 0  # the spawn pool
    first = (out / "results.json").read_text()
    stored = sorted(out.glob("runs/*/*/seed-*/result.json"))
    assert len(stored) == 4
    mtimes = [p.stat().st_mtime_ns for p in stored]
    capsys.readouterr()

    def refuse(*_args, **_kwargs):
        raise AssertionError("a finished run was trained again")

    monkeypatch.setattr(runtime.baselines, "run_method", refuse)
    assert _bench(out, "--workers", "1") == 0
    assert "0 trained now, 4 found finished" in capsys.readouterr().out
    assert [p.stat().st_mtime_ns for p in stored] == mtimes
    assert (out / "results.json").read_text() == first

    moved = tmp_path / "elsewhere" / "copy"  # a copy at another path, run from another folder
    shutil.copytree(out, moved)
    monkeypatch.chdir(tmp_path / "elsewhere")
    assert _bench(moved, "--workers", "1") == 0
    assert "0 trained now, 4 found finished" in capsys.readouterr().out

    doc = _strict(first)
    assert len(doc["runs"]) == 4
    for run in doc["runs"]:
        assert run["censored"] == (not run["reached"])
        if run["censored"]:
            assert run["time_to_threshold"] == run["source_interactions"] + run["target_interactions"]
    table = (out / "table.md").read_text()
    assert "| agcl-graph |" in table and "| scratch |" in table
    assert "best AGCL agcl-graph" in table and "vs best other scratch" in table
    assert "KM median [95 % CI]" in table and "log-rank" in table
    assert (out / "survival.png").read_bytes().startswith(b"\x89PNG")
    summary = {s["method"]: s for s in doc["summary"]}
    assert {"km_median", "km_ci", "iqm", "iqm_ci", "cpu_time_s", "cell_cpu_time_s"} <= set(summary["scratch"])
    assert summary["scratch"]["cell_cpu_time_s"] == pytest.approx(
        sum(r["cpu_time_s"] for r in doc["runs"] if r["method"] == "scratch")
    )
    (comparison,) = doc["comparisons"]
    assert {"logrank_p", "improvement", "improvement_ci"} <= set(comparison)

    assert _bench(out, "--workers", "1", "--budget", "2000") == EXIT_USER
    err = capsys.readouterr().err
    assert "budget 3000 instead of 2000" in err and "--out" in err


# --- the report, on hand-made results ----------------------------------------------------------------------


def _result(method: str, seed: int, time: int, reached: bool, final: float = 0.5) -> MethodResult:
    return MethodResult(
        method=method,
        seed=seed,
        budget=5000,
        reached=reached,
        time_to_threshold=time,
        source_interactions=0,
        target_interactions=time,
        final_success=final,
        wall_time_s=1.0,
        curve=((0, 0.0), (time, 0.8)),
    )


def test_table_marks_censored_runs_and_gives_km_medians():
    runs = [
        Run("t", _result("scratch", 0, 1000, True)),
        Run("t", _result("scratch", 1, 5000, False)),
        Run("t", _result("agcl-graph", 0, 800, True)),
        Run("t", _result("agcl-graph", 1, 1200, True)),
    ]
    stats = {s.method: s for s in method_stats(runs)}
    assert stats["scratch"].mean == 3000 and stats["scratch"].reached == 1  # secondary, at the bound
    assert stats["agcl-graph"].mean == 1000 and stats["agcl-graph"].median == 1000
    # KM: half of scratch's seeds reached by 1,000 (S = 1/2), half of agcl-graph's by 800
    assert (stats["scratch"].km_median, stats["scratch"].km_ci) == (1000, (1000, None))
    assert (stats["agcl-graph"].km_median, stats["agcl-graph"].km_ci) == (800, (800, None))
    table = table_markdown(list(stats.values()), [], {"t": {"budget": 5000}})
    rows = {line.split("|")[1].strip(): line for line in table.splitlines() if line.startswith("| ")}
    assert "5,000*" in rows["scratch"] and "1/2" in rows["scratch"] and "1,000 [1,000–∞]" in rows["scratch"]
    assert "*" not in rows["agcl-graph"] and "800 [800–∞]" in rows["agcl-graph"]
    assert "censored" in table and "Kaplan–Meier" in table and "IQM" in table  # the legend


def test_the_comparison_takes_the_best_of_each_side():
    times = {"agcl-graph": [100, 120, 110], "agcl-sequence": [400, 420, 410], "scratch": [300, 310, 290]}
    times["gsrs"] = [900, 950, 1000]
    runs = [Run("t", _result(m, s, t, True)) for m, ts in times.items() for s, t in enumerate(ts)]
    (c,) = compare(method_stats(runs))
    assert (c.agcl, c.other) == ("agcl-graph", "scratch")
    assert (c.agcl_km_median, c.other_km_median) == (110, 300)
    assert c.logrank_z is not None and c.logrank_z > 0 and c.logrank_p == pytest.approx(0.0246, abs=1e-4)
    assert c.welch_t is not None and c.welch_t < 0 and c.welch_p is not None and c.welch_p < 0.01
    assert c.verdict == "agcl-graph reaches the threshold sooner than scratch (log-rank p = 0.0246)"
    (tied,) = compare(method_stats([Run("t", _result(m, s, 100, True)) for m in times for s in range(2)]))
    assert tied.logrank_p is None and tied.welch_t is None and tied.welch_p is None
    assert tied.verdict == "no log-rank test (undefined)"


def test_results_document_is_strict_json():
    runs = [
        Run("t", _result("scratch", 0, 100, True, final=math.nan)),
        Run("t", _result("agcl-graph", 0, 50, True)),
    ]
    stats = method_stats(runs)
    doc = results_document({"budget": math.inf}, runs, stats, compare(stats))
    doc = _strict(json.dumps(doc, allow_nan=False))
    assert doc["runs"][1]["final_success"] is None and doc["settings"]["budget"] is None


def test_mean_curve_starts_with_the_last_seed_and_holds_the_last_value():
    grid, mean, _ = mean_curve([[(100, 0.0), (200, 1.0)], [(300, 0.5)]], budget=400, points=5)
    assert list(grid) == [0, 100, 200, 300, 400]
    assert all(math.isnan(v) for v in mean[:3])  # the second seed's curve begins at 300
    assert mean[3] == pytest.approx(0.75) and mean[4] == pytest.approx(0.75)


# --- bad input ---------------------------------------------------------------------------------------------


def test_unknown_experiment_method_or_task_exit_2(tmp_path, capsys):
    assert main(["bench", "no-such-experiment"]) == EXIT_USER
    err = capsys.readouterr().err
    assert "unknown experiment 'no-such-experiment'" in err and "gridworld" in err
    assert main(["bench", str(TINY), "--methods", "scratch,qrm-typo"]) == EXIT_USER
    assert "qrm-typo" in capsys.readouterr().err
    assert main(["bench", str(TINY), "--tasks", "nope"]) == EXIT_USER
    assert "nope" in capsys.readouterr().err
    exp = _toml(
        tmp_path,
        'task = "EXAMPLES/tree_and_rock.agcl"\nmethods = ["scratch", "no-such-method"]\nbudget = 10\n',
    )
    assert main(["bench", str(exp), "--out", str(tmp_path / "o")]) == EXIT_USER
    err = capsys.readouterr().err
    assert "no-such-method" in err and "known methods: " in err and "agcl-graph" in err
    assert not (tmp_path / "o").exists()  # nothing written before the checks pass
    assert main(["bench", str(TINY), "--set", "no_such_option=1", "--out", str(tmp_path / "o")]) == EXIT_USER
    assert "no_such_option" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
    bad = _toml(tmp_path, 'task = "EXAMPLES/tree_and_rock.agcl"\nmethods = ["scratch"]\nbudget = 0\n')
    assert main(["bench", str(bad)]) == EXIT_USER
    assert "budget" in capsys.readouterr().err


def test_every_shipped_experiment_loads():
    names = known_experiments()
    assert {"gridworld", "distractor", "noisy", "subset", "scaling"} <= set(names)
    for name in names:
        exp = load_experiment(name)
        assert exp.seeds >= 10, name  # enough seeds for the KM medians and the log-rank test
        assert exp.tasks and all(t.file.is_file() for t in exp.tasks)
        assert {"agcl-graph", "scratch"} <= set(exp.methods)
        assert set(exp.methods) <= set(METHODS)
    assert len(load_experiment("scaling").tasks) >= 6
    assert load_experiment("noisy").noise_seed == "per-run"
    assert os.path.basename(str(load_experiment("gridworld").tasks[0].file)) == "pogo_stick.agcl"


@pytest.mark.parametrize("name", known_experiments())
def test_every_shipped_experiment_compiles_a_plan_for_each_of_its_methods(name, tmp_path):
    """What `agcl bench NAME` checks before it trains: each method's plan of each task compiles for
    that task's world (a method the world refuses, such as `agcl-auto` without a cost model for it, fails)."""
    prepared = prepare(BenchOptions(name, seeds=1, out=tmp_path / "out"))
    exp = prepared.experiment
    assert {(job.task, job.method) for job in prepared.jobs} == {
        (task.name, method) for task in exp.tasks for method in exp.methods
    }
    assert not (tmp_path / "out").exists()


def test_ray_gives_the_numbers_of_the_in_process_run(tmp_path):
    pytest.importorskip("ray")
    docs = []
    for executor, workers in (("local", "1"), ("ray", "2")):
        out = tmp_path / executor
        argv = ["bench", str(TINY), "--methods", "scratch", "--budget", "2000", "--out", str(out)]
        assert main([*argv, "--executor", executor, "--workers", workers]) == 0
        runs = _strict((out / "results.json").read_text())["runs"]
        docs.append([{k: v for k, v in r.items() if k not in ("wall_time_s", "cpu_time_s")} for r in runs])
    assert docs[0] == docs[1] and len(docs[0]) == 2


def test_run_method_measures_cpu_seconds(tmp_path, monkeypatch):
    """run_method records the CPU seconds the method used (busy work of at least 0.2 s here)."""
    import time

    import runtime.baselines as baselines

    def busy(plan, out_dir, settings, config, progress=None):
        end = time.process_time() + 0.2
        while time.process_time() < end:
            pass
        return baselines.MethodResult("x", 0, 1, True, 1, 0, 1, 1.0, ())

    monkeypatch.setattr(baselines, "method_function", lambda name: busy)
    result = baselines.run_method("scratch", None, tmp_path, None, None)
    assert result.cpu_time_s >= 0.2 - 0.02  # os.times counts 10 ms ticks: user and system may each lose one
    assert result.wall_time_s > 0.15
