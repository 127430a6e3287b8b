"""`agcl bench --batch-seeds K`: a single-task method's seeds trained K at a time in one worker (in lockstep,
updates batched) give the runs of `--batch-seeds 1`, in the same run files, and resume across both modes."""

from __future__ import annotations

import json
from pathlib import Path

from agcl.bench.runner import bench_units
from agcl.cli import main
from tests.agcl.test_bench import _strict, _toml

EXPERIMENT = """task = "EXAMPLES/tree_and_rock.agcl"
methods = ["agcl-graph", "scratch", "gsrs"]
seeds = 3
budget = 1500
[dqn]
learning_starts = 300
batch_size = 32
hidden = "16,16"
num_envs = 8
"""
TIMES = ("wall_time_s", "cpu_time_s")


def _untimed(doc: dict) -> dict:
    return {k: v for k, v in doc.items() if k not in TIMES}


def _run_files(out: Path) -> dict[str, dict]:
    files = {}
    for path in sorted(out.glob("runs/*/*/seed-*/result.json")):
        doc = json.loads(path.read_text())
        doc["result"] = _untimed(doc["result"])
        files[str(path.relative_to(out))] = doc
    return files


def test_batched_seeds_give_the_runs_of_unbatched_ones_and_resume_across_modes(tmp_path, capsys):
    exp = str(_toml(tmp_path, EXPERIMENT))
    outs = {k: tmp_path / f"batch-{k}" for k in (1, 2)}
    for k, out in outs.items():
        assert main(["bench", exp, "--workers", "1", "--batch-seeds", str(k), "--out", str(out)]) == 0
    plain, batched = (_run_files(out) for out in outs.values())
    assert sorted(plain) == sorted(batched) and len(plain) == 9
    for name, doc in batched.items():
        entry = doc.pop("lockstep", None)
        method, seed = Path(name).parts[2], int(Path(name).parts[3].removeprefix("seed-"))
        if method == "agcl-graph" or seed == 2:  # a curriculum; the last seed of a cell of 3 in pairs: alone
            assert entry is None, name
        else:  # seeds 0 and 1 of scratch and of gsrs, together
            assert entry["seeds"] == [0, 1] and entry["batched_updates"] > 0, name
        assert doc == plain[name], name  # interactions, curve, details, plan, budget, platform: the same
    for doc in plain.values():
        assert "lockstep" not in doc
    runs = [_strict((out / "results.json").read_text())["runs"] for out in outs.values()]
    assert [_untimed(r) for r in runs[0]] == [_untimed(r) for r in runs[1]]
    assert all(r["cpu_time_s"] > 0 for r in runs[1])
    capsys.readouterr()
    for k, out in ((1, outs[2]), (3, outs[1])):  # each mode resumes the other's runs
        assert main(["bench", exp, "--workers", "1", "--batch-seeds", str(k), "--out", str(out)]) == 0
        assert "0 trained now, 9 found finished" in capsys.readouterr().out


def test_units_group_a_single_task_cell_k_seeds_at_a_time_and_nothing_else():
    from agcl.bench.plans import Job

    jobs = [Job("t", m, s, 100, None, None) for s in range(5) for m in ("agcl-graph", "scratch", "gsrs")]
    keys = [[(j.method, j.seed) for j in unit] for unit in bench_units(jobs, 2)]
    assert keys == [
        [("agcl-graph", 0)],
        [("scratch", 0), ("scratch", 1)],
        [("gsrs", 0), ("gsrs", 1)],
        [("agcl-graph", 1)],
        [("agcl-graph", 2)],
        [("scratch", 2), ("scratch", 3)],
        [("gsrs", 2), ("gsrs", 3)],
        [("agcl-graph", 3)],
        [("agcl-graph", 4)],
        [("scratch", 4)],
        [("gsrs", 4)],
    ]
    assert bench_units(jobs, 1) == [(j,) for j in jobs]
    assert main(["bench", "gridworld", "--batch-seeds", "0"]) == 2
