"""Hostile plans: a compiled plan with one value changed is refused by `agcl run` with exit 2, a message that
names where in the plan the value is, and nothing written in --out (no training, no allocation first)."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from agcl.cli import main
from agcl_dsl.clitools import EXIT_USER
from tests.runtime.compiled import write_plan_with_options

OPTIONS = {"learning_starts": 300, "batch_size": 32, "hidden": "16,16", "num_envs": 8}


def _set(*path: Any, value: Any) -> Callable[[dict], None]:
    def edit(data: dict) -> None:
        node = data
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value

    return edit


def _rename_n1(new: str) -> Callable[[dict], None]:
    """Vertex n1 renamed everywhere (vertices, edges, stages): only the id itself is wrong."""

    def edit(data: dict) -> None:
        cur = data["curriculum"]
        for v in cur["vertices"]:
            v["id"] = new if v["id"] == "n1" else v["id"]
        for e in cur["edges"]:
            e["src"], e["dst"] = (new if x == "n1" else x for x in (e["src"], e["dst"]))
        cur["stages"] = [[new if x == "n1" else x for x in s] for s in cur["stages"]]

    return edit


NAN, INF = math.nan, math.inf
V0 = ("curriculum", "vertices", 0)
SETTINGS = ("environment", "settings")
# (case, edit of the plan's JSON data, what the message must name)
CASES = [
    ("nan beta", _set("curriculum", "edges", 0, "beta", value=NAN), "$.curriculum.edges[0].beta"),
    ("beta sum", _set("curriculum", "edges", 0, "beta", value=0.2), "$.curriculum.edges"),
    ("inf threshold", _set("training", "threshold", "value", value=INF), "$.training.threshold.value"),
    ("success > 1", _set("training", "threshold", "value", value=1.5), "$.training.threshold.value"),
    ("float budget", _set("training", "budget", value=1e30), "$.training.budget"),
    ("huge budget", _set("training", "budget", value=10**30), "$.training.budget"),
    ("negative count", _set(*V0, "initial", "rocks.env", value=-3.0), "$.curriculum.vertices[0]"),
    ("huge world", _set(*V0, "initial", "world_size.width", value=1e5), "$.curriculum.vertices[0]"),
    ("undeclared param", _set(*V0, "initial", "gold.env", value=1.0), "$.curriculum.vertices[0].initial"),
    ("nan lr", _set("training", "options", "lr", value=NAN), "$.training.options.lr"),
    ("nan goal reward", _set("environment", "settings", "goal_reward", value=NAN), "goal_reward"),
    ("target_update 0", _set("training", "options", "target_update", value=0), "target_update"),
    ("batch_size 0", _set("training", "options", "batch_size", value=0), "batch_size"),
    ("buffer_size 0", _set("training", "options", "buffer_size", value=0), "buffer_size"),
    ("num_envs 0", _set("training", "options", "num_envs", value=0), "num_envs"),
    ("num_envs 2.7", _set("training", "options", "num_envs", value=2.7), "num_envs"),
    ("double_dqn text", _set("training", "options", "double_dqn", value="false"), "double_dqn"),
    ("gamma > 1", _set("training", "options", "gamma", value=1.5), "gamma"),
    ("dfa initial", _set("dfa", "initial", value=99), "$.dfa.initial"),
    ("dfa edge dst", _set("dfa", "edges", 0, "dst", value=99), "$.dfa.edges[0].dst"),
    ("dfa num_states", _set("dfa", "num_states", value=10**9), "$.dfa.num_states"),
    ("dfa states w/o edges", _set("dfa", "num_states", value=6), "$.dfa.num_states"),
    ("window 1e30", _set("training", "threshold", "window", value=1e30), "$.training.threshold.window"),
    ("window float", _set("training", "source_threshold", "window", value=2.5), "source_threshold.window"),
    ("id .", _rename_n1("."), "$.curriculum.vertices[0].id"),
    ("id ..", _rename_n1(".."), "$.curriculum.vertices[0].id"),
    ("bool seed", _set("seed", value=True), "$.seed"),
    ("events_per_step 0", _set("environment", "events_per_step", value=0), "$.environment.events_per_step"),
    ("goal reward 1e308", _set(*SETTINGS, "goal_reward", value=1e308), "$.environment.settings.goal_reward"),
    (
        "goal reward 3.5e38",
        _set(*SETTINGS, "goal_reward", value=3.5e38),
        "$.environment.settings.goal_reward",
    ),
    (
        "step reward -1e308",
        _set(*SETTINGS, "step_reward", value=-1e308),
        "$.environment.settings.step_reward",
    ),
    ("max_steps 1e19", _set(*SETTINGS, "max_steps", value=10**19), "$.environment.settings.max_steps"),
    ("reward_scale 1e16", _set("training", "options", "reward_scale", value=1e16), "options.reward_scale"),
]


@pytest.fixture(scope="module")
def plan_data(tmp_path_factory) -> dict:
    path = write_plan_with_options("tree_and_rock", tmp_path_factory.mktemp("plan") / "plan.json", OPTIONS)
    return json.loads(path.read_text())


def _refused(text: str, tmp_path: Path, capsys) -> str:
    plan = tmp_path / "hostile.json"
    plan.write_text(text)
    out = tmp_path / "out"
    assert main(["run", str(plan), "--out", str(out), "--workers", "1"]) == EXIT_USER
    assert not out.exists() or not any(out.iterdir())
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err


def test_the_unchanged_plan_passes_the_checks(plan_data, tmp_path):
    """The table's plans differ from a valid one by one value (so each refusal is that value's)."""
    from agcl.cli import _parser
    from runtime.cli import _prepare

    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(plan_data))
    args = _parser().parse_args(["run", str(plan), "--out", str(tmp_path / "out")])
    assert _prepare(args)[0].curriculum.vertices[0].id == "n1"
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("case", "edit", "where"), CASES, ids=[c[0] for c in CASES])
def test_a_hostile_value_is_refused_before_anything_is_written(
    case, edit, where, plan_data, tmp_path, capsys
):
    data = json.loads(json.dumps(plan_data))
    edit(data)
    err = _refused(json.dumps(data), tmp_path, capsys)  # NaN/Infinity as Python's json writes them
    assert where in err, err


def test_a_key_written_twice_is_refused_at_its_objects_path(plan_data, tmp_path, capsys):
    text = json.dumps(plan_data).replace('"max_steps":', '"max_steps": 5, "max_steps":', 1)
    err = _refused(text, tmp_path, capsys)
    assert "E203" in err and "$.environment.settings" in err and "'max_steps' is written twice" in err, err


def test_deep_nesting_is_a_user_error(tmp_path, capsys):
    err = _refused("[" * 100_000 + "]" * 100_000, tmp_path, capsys)
    assert "nested too deeply" in err and "E202" in err
