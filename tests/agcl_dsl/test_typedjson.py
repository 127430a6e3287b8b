"""agcl_dsl.typedjson: strict decoding with JSON paths, canonical encoding, and a generated schema that
accepts exactly what decode accepts (checked with jsonschema on random JSON values)."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Annotated, Literal

import jsonschema
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agcl_dsl.typedjson import (
    AS_OBJECT,
    Doc,
    MinItems,
    OneOf,
    Pattern,
    Range,
    ShapeError,
    decode,
    encode,
    json_schema,
    loads,
    optional,
    strict_validator,
)


@dataclass(frozen=True, slots=True)
class Inner:
    """A nested record."""

    count: Annotated[int, Range(0, 10)]
    ratio: float


@dataclass(frozen=True, slots=True)
class Outer:
    name: Annotated[str, Pattern(r"^[a-z]+$"), Doc("lower case")]
    flag: bool
    kind: Literal["a", "b"]
    algo: Annotated[str, OneOf(("x", "y"))]
    limit: Annotated[int, Range(minimum=1)] | None
    inner: Inner
    others: Annotated[tuple[Inner, ...], MinItems(1)]
    pair: tuple[str, bool]
    states: frozenset[int]
    values: Annotated[tuple[tuple[Annotated[str, Pattern(r"^k")], float], ...], AS_OBJECT]
    anything: bool | int | float | str


GOOD = {
    "name": "abc",
    "flag": True,
    "kind": "a",
    "algo": "x",
    "limit": None,
    "inner": {"count": 3, "ratio": 0.5},
    "others": [{"count": 0, "ratio": 1}],
    "pair": ["p", False],
    "states": [3, 1, 2],
    "values": {"kb": 2.0, "ka": 1},
    "anything": "text",
}


def _with(path: tuple, value) -> dict:
    data = json.loads(json.dumps(GOOD))
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


def test_decode_builds_the_instance_and_encode_writes_it_back_canonically():
    out = decode(Outer, GOOD)
    assert out.values == (("ka", 1.0), ("kb", 2.0)) and isinstance(out.values[0][1], float)
    assert out.others == (Inner(0, 1.0),) and out.states == frozenset({1, 2, 3}) and out.pair == ("p", False)
    data = encode(out)
    assert data["states"] == [1, 2, 3] and list(data["values"]) == ["ka", "kb"]
    assert decode(Outer, data) == out and encode(decode(Outer, data)) == data


@pytest.mark.parametrize(
    ("path", "value", "where"),
    [
        (("flag",), "false", "$.flag"),
        (("flag",), 1, "$.flag"),
        (("inner", "count"), 2.7, "$.inner.count"),
        (("inner", "count"), 2.0, "$.inner.count"),
        (("inner", "count"), True, "$.inner.count"),
        (("inner", "count"), 11, "$.inner.count"),
        (("inner", "ratio"), math.nan, "$.inner.ratio"),
        (("inner", "ratio"), math.inf, "$.inner.ratio"),
        (("inner", "ratio"), 10**400, "$.inner.ratio"),
        (("inner", "ratio"), "0.5", "$.inner.ratio"),
        (("others",), [], "$.others"),
        (("others", 0, "extra"), 1, "$.others[0]"),
        (("kind",), "c", "$.kind"),
        (("algo",), "z", "$.algo"),
        (("name",), "ABC", "$.name"),
        (("limit",), 0, "$.limit"),
        (("pair",), ["p"], "$.pair"),
        (("pair", 1), "no", "$.pair[1]"),
        (("states", 1), "1", "$.states[1]"),
        (("values", "ka"), None, "$.values.ka"),
        (("values", "bad"), 1.0, "$.values.bad"),
        (("anything",), None, "$.anything"),
        (("anything",), [1], "$.anything"),
    ],
)
def test_decode_is_strict_and_names_the_path(path, value, where):
    with pytest.raises(ShapeError) as err:
        decode(Outer, _with(path, value))
    assert err.value.path == where


def test_missing_and_unknown_keys_are_named():
    data = dict(GOOD)
    del data["flag"]
    with pytest.raises(ShapeError, match="missing key 'flag'"):
        decode(Outer, data)
    with pytest.raises(ShapeError, match="unexpected key 'zzz'"):
        decode(Outer, {**GOOD, "zzz": 1})


def test_the_schema_states_types_bounds_and_descriptions():
    schema = json_schema(Outer, title="t")
    assert schema["title"] == "t" and schema["required"] == sorted(GOOD)
    props = schema["properties"]
    assert props["name"] == {"type": "string", "pattern": "^[a-z]+$", "description": "lower case"}
    assert props["limit"] == {"type": ["integer", "null"], "minimum": 1}
    assert props["kind"] == {"enum": ["a", "b"]} and props["algo"]["enum"] == ["x", "y"]
    assert props["values"]["propertyNames"] == {"pattern": "^k"}
    assert schema["$defs"]["Inner"]["description"] == "A nested record."
    assert "description" not in schema  # Outer's docstring is dataclass's generated one


JSON = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-3, 12)
    | st.floats(-2, 2)
    | st.sampled_from(["a", "x", "k1", "P"]),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.sampled_from(["ka", "count", "b"]), inner),
    max_leaves=6,
)
FIELDS = sorted(GOOD)


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(FIELDS), st.data())
def test_decode_accepts_exactly_what_the_schema_accepts(field, data):
    """One field replaced by a random JSON value (or a part of it, for nested ones): both agree."""
    value = data.draw(JSON)
    doc = _with((field,), value)
    if isinstance(GOOD[field], dict | list) and data.draw(st.booleans()) and GOOD[field]:
        key = data.draw(st.sampled_from(sorted(GOOD[field]) if isinstance(GOOD[field], dict) else [0]))
        doc = _with((field, key), value)
    validator = strict_validator(json_schema(Outer))
    try:
        decode(Outer, doc)
        decoded = True
    except ShapeError:
        decoded = False
    assert decoded == validator.is_valid(doc), doc


def test_the_schema_is_a_valid_draft_2020_12_schema():
    assert jsonschema.Draft202012Validator.check_schema(json_schema(Outer)) is None


class _Located(ValueError):
    """An error that prints with a location of its own, as agcl_dsl.diagnostics.UserError does."""

    def __init__(self, message: str):
        super().__init__(f"elsewhere.json: $.x: {message}")
        self.message = message


@dataclass(frozen=True, slots=True)
class Checked:
    low: int
    high: int

    def __post_init__(self) -> None:
        if self.low > self.high:
            raise ValueError(f"low {self.low} above high {self.high}")
        if self.low == self.high:
            raise _Located("low equals high")


@dataclass(frozen=True, slots=True)
class HoldsChecked:
    checked: tuple[Checked, ...]


@pytest.mark.parametrize(
    ("pair", "message"),
    [({"low": 2, "high": 1}, "low 2 above high 1"), ({"low": 1, "high": 1}, "low equals high")],
)
def test_a_constructors_error_fails_at_the_records_path_with_its_message(pair, message):
    with pytest.raises(ShapeError) as info:
        decode(HoldsChecked, {"checked": [{"low": 0, "high": 1}, pair]})
    assert str(info.value) == f"$.checked[1]: {message}"


@dataclass(frozen=True, slots=True)
class WithDefaults:
    name: str
    mode: Literal["p", "q"] = optional("p")
    count: Annotated[int, Range(0, 5)] = optional(1)
    plain: int = 3  # a plain default: still required and written


def test_an_optional_field_is_left_out_when_it_holds_its_default_and_read_back_as_it():
    assert encode(WithDefaults("a")) == {
        "name": "a",
        "plain": 3,
    }  # optional fields leave old bytes as they were
    assert encode(WithDefaults("a", "q", 2)) == {"name": "a", "mode": "q", "count": 2, "plain": 3}
    assert decode(WithDefaults, {"name": "a", "plain": 3}) == WithDefaults("a")
    assert decode(WithDefaults, {"name": "a", "mode": "p", "plain": 3}) == WithDefaults("a")  # written anyway
    with pytest.raises(ShapeError) as err:
        decode(WithDefaults, {"name": "a", "count": 9, "plain": 3})
    assert err.value.path == "$.count"
    with pytest.raises(ShapeError, match="missing key 'name'"):
        decode(WithDefaults, {"mode": "q", "plain": 3})
    with pytest.raises(ShapeError, match="missing key 'plain'"):  # a plain default is no licence to omit
        decode(WithDefaults, {"name": "a"})
    with pytest.raises(ShapeError, match="unexpected key 'zzz'"):
        decode(WithDefaults, {"name": "a", "plain": 3, "zzz": 1})
    schema = json_schema(WithDefaults)
    assert sorted(schema["required"]) == ["name", "plain"]
    assert schema["properties"]["mode"] == {"enum": ["p", "q"], "default": "p"}
    validator = strict_validator(schema)
    docs = ({"name": "a", "plain": 3}, {"name": "a", "count": 9, "plain": 3}, {"mode": "q"}, {"name": "a"})
    for doc in (*docs, {"name": "a", "mode": "r", "plain": 3}):
        try:
            decode(WithDefaults, doc)
            decoded = True
        except ShapeError:
            decoded = False
        assert decoded == validator.is_valid(doc), doc


@pytest.mark.parametrize(
    ("text", "where", "key"),
    [
        ('{"a": 1, "a": 2}', "$", "a"),
        ('{"a": 1, "b": [{"c": 1}, {"d": 2, "e": 0, "d": 3}]}', "$.b[1]", "d"),
        ('[0, {"k": {"z": 0, "y": 1, "z": 2}}, {"q": 1, "q": 1}]', "$[1].k", "z"),  # the first by its start
        ('{"x": {"v": 1, "v": 2}, "x": 3}', "$", "x"),  # the outer object starts first
    ],
)
def test_loads_refuses_a_key_written_twice_at_the_objects_path(text, where, key):
    with pytest.raises(ShapeError, match=f"the key '{key}' is written twice") as err:
        loads(text)
    assert err.value.path == where


def test_loads_reads_what_json_reads():
    text = '{"a": [1, 2.5, {"b": null, "c": "x"}], "d": {}, "e": true}'
    assert loads(text) == json.loads(text)
    assert type(loads(text)["d"]) is dict
