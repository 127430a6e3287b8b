"""plan.json: canonical bytes, atomic writes, schema and integrity checks that name the failing JSON path."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from solver.compile import compile_path
from solver.plan import PlanError, dump_plan, load_plan, plan_text, plan_to_json, validate_schema

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def plan():
    return compile_path(EXAMPLES / "pogo_stick.agcl")


def test_round_trip_and_canonical_bytes(plan, tmp_path):
    path = tmp_path / "plan.json"
    dump_plan(plan, path)
    text = path.read_text(encoding="utf-8")
    assert text.endswith("}\n")
    assert text == plan_text(plan)
    assert json.dumps(json.loads(text), sort_keys=True, indent=2, ensure_ascii=False) + "\n" == text
    assert load_plan(path) == plan
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]  # no temporary file left


def test_same_input_and_seed_give_the_same_bytes(plan, tmp_path):
    dump_plan(compile_path(EXAMPLES / "pogo_stick.agcl"), tmp_path / "b.json")
    assert (tmp_path / "b.json").read_text(encoding="utf-8") == plan_text(plan)


def test_schema_accepts_the_plan(plan):
    validate_schema(plan_to_json(plan))


def _write(tmp_path, data) -> Path:
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(data), encoding="utf-8")
    return p


@pytest.mark.parametrize(
    ("corrupt", "where"),
    [
        (lambda d: d.pop("seed"), "$"),
        (
            lambda d: d["curriculum"]["vertices"][0].__setitem__("sim_t", "high"),
            "$.curriculum.vertices[0].sim_t",
        ),
        (lambda d: d["curriculum"]["edges"][1].__setitem__("beta", 2.0), "$.curriculum.edges[1].beta"),
        (lambda d: d["dfa"].__setitem__("num_states", 0), "$.dfa.num_states"),
        (lambda d: d["solver"].__setitem__("candidates", "many"), "$.solver.candidates"),
        (lambda d: d.__setitem__("extra", 1), "$"),
    ],
)
def test_schema_errors_name_the_path(plan, tmp_path, corrupt, where):
    data = copy.deepcopy(plan_to_json(plan))
    corrupt(data)
    with pytest.raises(PlanError) as err:
        load_plan(_write(tmp_path, data))
    assert err.value.path == where


@pytest.mark.parametrize(
    ("corrupt", "where", "words"),
    [
        (lambda c: c["edges"][0].__setitem__("src", "ghost"), "$.curriculum.edges[0].src", "unknown vertex"),
        (lambda c: c["edges"][0].__setitem__("beta", 0.5), "$.curriculum.edges", "sum to"),
        (lambda c: c["stages"].reverse(), "$.curriculum.stages", "last stage"),
        (lambda c: c["stages"].insert(0, c["stages"].pop(1)), "$.curriculum.edges", "stage order"),
        (
            lambda c: c["vertices"][1].__setitem__("id", c["vertices"][0]["id"]),
            "$.curriculum.vertices",
            "unique",
        ),
        (
            lambda c: c["vertices"][0].__setitem__("dfa_node", 99),
            "$.curriculum.vertices[0].dfa_node",
            "DFA state",
        ),
    ],
)
def test_integrity_errors(plan, tmp_path, corrupt, where, words):
    data = copy.deepcopy(plan_to_json(plan))
    corrupt(data["curriculum"])
    with pytest.raises(PlanError, match=words) as err:
        load_plan(_write(tmp_path, data))
    assert err.value.path.startswith(where)


def test_cycle_is_rejected(plan, tmp_path):
    data = copy.deepcopy(plan_to_json(plan))
    cur = data["curriculum"]
    first = cur["edges"][0]
    cur["edges"].append({"src": first["dst"], "dst": first["src"], "jump": 0.1, "beta": 1.0})
    with pytest.raises(PlanError, match="cycle"):
        load_plan(_write(tmp_path, data))


def test_not_json_and_unreadable(tmp_path):
    bad = tmp_path / "x.json"
    bad.write_text("{ nope", encoding="utf-8")
    with pytest.raises(PlanError, match="not JSON"):
        load_plan(bad)
    with pytest.raises(PlanError, match="cannot read"):
        load_plan(tmp_path / "missing.json")


def test_a_failed_write_keeps_the_old_file(plan, tmp_path, monkeypatch):
    path = tmp_path / "plan.json"
    path.write_text("old", encoding="utf-8")

    def boom(*_args):
        raise OSError("disk full")

    monkeypatch.setattr("os.replace", boom)
    with pytest.raises(OSError):
        dump_plan(plan, path)
    assert path.read_text(encoding="utf-8") == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]
