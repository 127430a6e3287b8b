"""plan.json: canonical bytes, atomic writes, strict typed reading and integrity checks that name the failing
JSON path; what the loader refuses for its shape the generated schema refuses too."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from agcl_dsl.plan import PLAN_VERSION, PlanError, dump_plan, load_plan, plan_text, plan_to_json
from agcl_dsl.plan.schema import validate_schema
from solver.compile import compile_path

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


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
        (lambda d: d.__setitem__("observe_dfa_state", "false"), "$.observe_dfa_state"),
        (lambda d: d["training"].__setitem__("seeds", 2.7), "$.training.seeds"),
        (lambda d: d["training"].__setitem__("seeds", 2.0), "$.training.seeds"),
        (lambda d: d["training"].__setitem__("seeds", True), "$.training.seeds"),
        (lambda d: d["training"].__setitem__("algorithm", "ppo"), "$.training.algorithm"),
        (lambda d: d["curriculum"].__setitem__("kind", "tree"), "$.curriculum.kind"),
        (
            lambda d: d["curriculum"]["vertices"][0]["initial"].__setitem__("bad key", 1.0),
            "$.curriculum.vertices[0].initial.bad key",
        ),
        (lambda d: d["curriculum"]["vertices"][0].__setitem__("path", []), "$.curriculum.vertices[0].path"),
        (lambda d: d["dfa"]["edges"][0]["guard"].append([["x", 1]]), "$.dfa.edges[0].guard[1][0][1]"),
        (lambda d: d["dfa"].__setitem__("accepting", [-1]), "$.dfa.accepting[0]"),
        (lambda d: d["environment"]["settings"].__setitem__("size", [3]), "$.environment.settings.size"),
        (lambda d: d["solver"].__setitem__("time_s", -1.0), "$.solver.time_s"),
        (lambda d: d["environment"].__setitem__("events_per_step", 0), "$.environment.events_per_step"),
    ],
)
def test_shape_errors_name_the_path_and_the_schema_agrees(plan, tmp_path, corrupt, where):
    data = copy.deepcopy(plan_to_json(plan))
    corrupt(data)
    with pytest.raises(PlanError) as err:
        load_plan(_write(tmp_path, data))
    assert err.value.code == "E203"
    assert err.value.path == where
    with pytest.raises(PlanError):
        validate_schema(data)


def test_an_integer_beyond_floats_is_refused(plan, tmp_path):
    """JSON Schema's numbers are unbounded, so only the loader can refuse this one."""
    data = copy.deepcopy(plan_to_json(plan))
    data["curriculum"]["vertices"][0]["sim_g"] = 10**400
    with pytest.raises(PlanError, match="not a finite number") as err:
        load_plan(_write(tmp_path, data))
    assert err.value.path == "$.curriculum.vertices[0].sim_g"


def test_a_guard_outside_the_alphabet_is_refused_by_the_dfa(plan, tmp_path):
    data = copy.deepcopy(plan_to_json(plan))
    data["dfa"]["edges"][0]["guard"].append([["zz", True]])
    with pytest.raises(PlanError, match="'zz'") as err:
        load_plan(_write(tmp_path, data))
    assert err.value.path == "$.dfa"


@pytest.mark.parametrize(
    ("key", "first", "where"),
    [
        ("budget", "5", "$.training"),
        ("goal_reward", "1e308", "$.environment.settings"),
        ("version", '"x"', "$"),
    ],
)
def test_a_key_written_twice_is_refused_at_its_objects_path(plan, tmp_path, key, first, where):
    """Python's json keeps the last of two values silently, another reader the first: neither is read."""
    text = plan_text(plan)
    assert text.count(f'"{key}":') == 1
    path = tmp_path / "twice.json"
    path.write_text(text.replace(f'"{key}":', f'"{key}": {first}, "{key}":'), encoding="utf-8")
    with pytest.raises(PlanError, match=f"the key '{key}' is written twice") as err:
        load_plan(path)
    assert (err.value.code, err.value.path) == ("E203", where)


def test_another_version_is_refused_as_such(plan, tmp_path):
    data = plan_to_json(plan) | {"version": "agcl-plan/0"}
    with pytest.raises(PlanError, match=PLAN_VERSION) as err:
        load_plan(_write(tmp_path, data))
    assert (err.value.code, err.value.path) == ("E204", "$.version")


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


def test_one_target_vertex_named_target(plan, tmp_path):
    data = copy.deepcopy(plan_to_json(plan))
    data["curriculum"]["vertices"][0]["is_target"] = True
    with pytest.raises(PlanError, match="is_target") as err:
        load_plan(_write(tmp_path, data))
    assert err.value.path == "$.curriculum.vertices[0].is_target"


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
    bad.write_text("[" + "1" * 5000 + "]", encoding="utf-8")  # more digits than Python converts
    with pytest.raises(PlanError) as err:
        load_plan(bad)
    assert err.value.code == "E202"
    bad.write_text("[]", encoding="utf-8")
    with pytest.raises(PlanError, match="expected object") as err:
        load_plan(bad)
    assert err.value.path == "$"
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
