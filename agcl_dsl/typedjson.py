"""Typed JSON: frozen dataclasses with type hints as the one statement of a JSON document's shape.

One walker over the type hints gives the three things a file format needs, so they cannot disagree:
`encode(value)` (JSON data, ready for `json.dumps`), `decode(cls, data)` (strict: the instance, or a
`ShapeError` naming the JSON path of the first wrong value) and `json_schema(cls)` (JSON Schema 2020-12;
`strict_validator` checks data against it with jsonschema under the same JSON types decode uses). `loads`
reads JSON text as `json.loads` does, but refuses an object with a key written twice (at its JSON path).

Types, and their JSON:
- `str`, `bool`, `None`: string, boolean, null. `int`: a JSON integer (never a boolean, 2.0 or 1e30);
  `float`: a finite JSON number (an integer is read as a float). Nothing else is converted: "false" is
  not a boolean, 2.7 not an integer, NaN or Infinity (which Python's json reads) not a number.
- a union of those (`int | None`, `bool | int | float | str`): whichever of its JSON types the value has.
- `Literal["a", "b"]`: one of the values (`const` for one value).
- `tuple[T, ...]` and `Sequence[T]`: an array, read as a tuple; `tuple[A, B]`: an array of exactly those;
  `frozenset[T]`: an array, written sorted.
- `Annotated[tuple[tuple[K, V], ...], AS_OBJECT]`: an object (K a string type), read as its items sorted by
  key: a mapping kept hashable in a frozen dataclass.
- a dataclass: an object with exactly its fields; its own entry in the schema's `$defs`, with its docstring
  (when written, not dataclass's generated one) as description. Every field is required, unless it is
  declared `= optional(default)`: such a field is left out when it holds its default and read as the default
  when absent, so a field added that way leaves every existing document's bytes unchanged (the schema states
  it as optional, with its `default`). A plain `= value` default stays required and written: a document
  that lists every value (results.json's DQN options) keeps listing them.
Constraints ride on `Annotated[T, ...]`: `Range(minimum, maximum)`, `Pattern(regex)`, `MinItems(n)`,
`OneOf(values)` (an enum given at run time) and `Doc(text)` (the schema's description only).

Simplifications: optional fields only with a plain default value (no factories), no recursive types, dict keys
only from AS_OBJECT fields; a dataclass whose constructor raises ValueError or TypeError on decoded values
(its own `__post_init__` checks) fails at its path with that message (an error's `message` attribute, when it
has one, as a UserError does: not its own located text).
"""

from __future__ import annotations

import json
import math
import re
import types
import typing
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import MISSING, dataclass, field, fields, is_dataclass
from functools import cache
from typing import Annotated, Any, Literal

SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"


_OPTIONAL = "typedjson.optional"


def optional(default: Any) -> Any:
    """A field default that makes the field optional in JSON (module docstring): `x: int = optional(1)`."""
    return field(default=default, metadata={_OPTIONAL: True})


class ShapeError(ValueError):
    """JSON data that does not have the declared shape; `path` is where (`$`, `$.a[0].b`)."""

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message
        self._parts: list[str | int] = []  # innermost first, added as the error leaves each container

    @property
    def path(self) -> str:
        return "$" + "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in reversed(self._parts))

    def __str__(self) -> str:
        return f"{self.path}: {self.message}"


# --- constraints (Annotated metadata) ----------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Range:
    minimum: float | None = None
    maximum: float | None = None


@dataclass(frozen=True, slots=True)
class Pattern:
    regex: str  # matched with re.search, as JSON Schema's "pattern" is: anchor it


@dataclass(frozen=True, slots=True)
class MinItems:
    count: int


@dataclass(frozen=True, slots=True)
class OneOf:
    values: tuple[Any, ...]


@dataclass(frozen=True, slots=True)
class Doc:
    text: str


class _AsObject:
    def __repr__(self) -> str:
        return "AS_OBJECT"


AS_OBJECT: Any = _AsObject()


# --- the walker: one node per type, built once -------------------------------------------------------------


def _json_kind(x: Any) -> str:
    if x is None:
        return "null"
    if isinstance(x, bool):
        return "boolean"
    if isinstance(x, int):
        return "integer"
    if isinstance(x, float):
        return "number"
    if isinstance(x, str):
        return "string"
    if isinstance(x, list | tuple):
        return "array"
    if isinstance(x, dict):
        return "object"
    return type(x).__name__


_NAMES = {str: "string", bool: "boolean", int: "integer", float: "number", type(None): "null"}


class _Node(ABC):
    identity = False  # whether the JSON form is the value itself (scalars): encoders then skip the call

    def encode(self, x: Any) -> Any:
        return x

    @abstractmethod
    def decode(self, x: Any) -> Any: ...

    @abstractmethod
    def schema(self, defs: dict[str, Any]) -> dict[str, Any]: ...


class _Scalars(_Node):
    """One JSON scalar type or a union of them (`int | None`, `bool | int | float | str`)."""

    identity = True

    def __init__(self, kinds: tuple[str, ...]):
        self.kinds = kinds
        self.accepts = set(kinds) | ({"integer"} if "number" in kinds else set())
        self.exact = {t for t, k in _NAMES.items() if k in kinds and t is not float}  # returned as they are

    def decode(self, x: Any) -> Any:
        if type(x) in self.exact:  # the common case first: json gives exact types (bool is not int here)
            return x
        kind = _json_kind(x)
        if kind not in self.accepts:
            if kind == "number" and not math.isfinite(x) and "number" in self.kinds:
                raise ShapeError("not a finite number (NaN and Infinity are not JSON)")
            raise ShapeError(f"expected {' or '.join(self.kinds)}, not {kind} {_short(x)}")
        if kind == "number" and not math.isfinite(x):
            raise ShapeError("not a finite number (NaN and Infinity are not JSON)")
        if kind == "integer" and "integer" not in self.kinds:  # a float field given a JSON integer
            try:
                return float(x)
            except OverflowError:
                raise ShapeError(f"not a finite number ({_short(x)})") from None
        return x

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        return {"type": self.kinds[0] if len(self.kinds) == 1 else list(self.kinds)}


class _Optional(_Node):
    """`T | None` for a non-scalar T (scalars with None are one `_Scalars`)."""

    def __init__(self, inner: _Node):
        self.inner = inner

    def encode(self, x: Any) -> Any:
        return None if x is None else self.inner.encode(x)

    def decode(self, x: Any) -> Any:
        return None if x is None else self.inner.decode(x)

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        inner = self.inner.schema(defs)
        if isinstance(inner.get("type"), str):  # {"type": ["integer", "null"], "minimum": 1}
            return {**inner, "type": [inner["type"], "null"]}
        return {"anyOf": [inner, {"type": "null"}]}


class _Literal(_Node):
    identity = True

    def __init__(self, values: tuple[Any, ...]):
        self.values = values

    def decode(self, x: Any) -> Any:
        if not any(type(x) is type(v) and x == v for v in self.values):
            raise ShapeError(f"expected one of {list(self.values)}, not {_short(x)}")
        return x

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        return {"const": self.values[0]} if len(self.values) == 1 else {"enum": list(self.values)}


class _Array(_Node):
    def __init__(self, item: _Node, written_sorted: bool = False):
        self.item = item
        self.written_sorted = written_sorted

    def encode(self, x: Any) -> Any:
        items = sorted(x) if self.written_sorted else x
        if self.item.identity:
            return list(items)
        enc = self.item.encode
        return [enc(v) for v in items]

    def decode(self, x: Any) -> Any:
        if not isinstance(x, list):
            raise ShapeError(f"expected array, not {_json_kind(x)} {_short(x)}")
        dec = self.item.decode
        out = []
        for i, v in enumerate(x):
            try:
                out.append(dec(v))
            except ShapeError as e:
                e._parts.append(i)
                raise
        return frozenset(out) if self.written_sorted else tuple(out)

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        return {"type": "array", "items": self.item.schema(defs)}


class _Fixed(_Node):
    """`tuple[A, B]`: an array of exactly len(items) values."""

    def __init__(self, items: tuple[_Node, ...]):
        self.items = items

    def encode(self, x: Any) -> Any:
        if all(n.identity for n in self.items):
            return list(x)
        return [n.encode(v) for n, v in zip(self.items, x, strict=True)]

    def decode(self, x: Any) -> Any:
        if not isinstance(x, list) or len(x) != len(self.items):
            raise ShapeError(f"expected an array of {len(self.items)} values, not {_short(x)}")
        out = []
        for i, (node, v) in enumerate(zip(self.items, x, strict=True)):
            try:
                out.append(node.decode(v))
            except ShapeError as e:
                e._parts.append(i)
                raise
        return tuple(out)

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        n = len(self.items)
        return {
            "type": "array",
            "prefixItems": [node.schema(defs) for node in self.items],
            "minItems": n,
            "maxItems": n,
        }


class _Object(_Node):
    """A JSON object kept as its (key, value) items sorted by key."""

    def __init__(self, key: _Node, value: _Node):
        self.key = key
        self.value = value

    def encode(self, x: Any) -> Any:
        if self.value.identity:
            return dict(x)
        enc = self.value.encode
        return {k: enc(v) for k, v in x}

    def decode(self, x: Any) -> Any:
        if not isinstance(x, dict):
            raise ShapeError(f"expected object, not {_json_kind(x)} {_short(x)}")
        out = []
        for k in sorted(x):
            try:
                out.append((self.key.decode(k), self.value.decode(x[k])))
            except ShapeError as e:
                e._parts.append(k)
                raise
        return tuple(out)

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        out: dict[str, Any] = {"type": "object", "additionalProperties": self.value.schema(defs)}
        names = {k: v for k, v in self.key.schema(defs).items() if k != "type"}
        if names:
            out["propertyNames"] = names
        return out


class _Record(_Node):
    """A dataclass: an object with exactly its fields, those with a default written only when they differ."""

    def __init__(self, cls: type):
        self.cls = cls
        self.fields: list[tuple[str, _Node]] = []  # filled by _node (after registration: shared nodes)
        self.names: frozenset[str] = frozenset()
        self.defaults: dict[str, Any] = {}  # field → its default value (the field is optional)
        self.required: frozenset[str] = frozenset()

    def encode(self, x: Any) -> Any:
        out = {}
        for name, node in self.fields:
            value = getattr(x, name)
            if name in self.defaults and value == self.defaults[name]:
                continue
            out[name] = value if node.identity else node.encode(value)
        return out

    def decode(self, x: Any) -> Any:
        if not isinstance(x, dict):
            raise ShapeError(f"expected object, not {_json_kind(x)} {_short(x)}")
        keys = x.keys()
        if not (self.required <= keys <= self.names):
            missing = sorted(self.required - keys)
            if missing:
                raise ShapeError(f"missing key {missing[0]!r}")
            raise ShapeError(f"unexpected key {min(keys - self.names)!r}")
        values = {}
        for name, node in self.fields:
            if name not in x:
                values[name] = self.defaults[name]
                continue
            try:
                values[name] = node.decode(x[name])
            except ShapeError as e:
                e._parts.append(name)
                raise
        try:
            return self.cls(**values)
        except (ValueError, TypeError) as e:  # a UserError's own location is not here: its `message` only
            raise ShapeError(getattr(e, "message", None) or str(e)) from None

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        name = self.cls.__name__
        if name not in defs:
            defs[name] = {}  # claimed first: a type used twice is described once
            body: dict[str, Any] = {"type": "object"}
            doc = _docstring(self.cls)
            if doc:
                body["description"] = doc
            props = body["properties"] = {n: node.schema(defs) for n, node in self.fields}
            for n, node in self.fields:
                if n in self.defaults:
                    props[n] = {**props[n], "default": node.encode(self.defaults[n])}
            body["required"] = sorted(self.required)
            body["additionalProperties"] = False
            defs[name] = body
        return {"$ref": f"#/$defs/{name}"}


class _Constrained(_Node):
    """A node with Annotated constraints: checked after the inner node decodes, stated in its schema."""

    def __init__(self, inner: _Node, meta: tuple[Any, ...]):
        self.inner = inner
        self.meta = meta
        self.identity = inner.identity
        self.encode = inner.encode  # type: ignore[method-assign]

    def decode(self, x: Any) -> Any:
        value = self.inner.decode(x)
        if value is None:  # as in JSON Schema, the keywords constrain the other types only
            return value
        for m in self.meta:
            if isinstance(m, Range):
                if m.minimum is not None and value < m.minimum:
                    raise ShapeError(f"{_short(value)} is less than the minimum {_number(m.minimum)}")
                if m.maximum is not None and value > m.maximum:
                    raise ShapeError(f"{_short(value)} is greater than the maximum {_number(m.maximum)}")
            elif isinstance(m, Pattern) and not re.search(m.regex, value):
                raise ShapeError(f"{_short(value)} does not match {m.regex!r}")
            elif isinstance(m, MinItems) and len(value) < m.count:
                raise ShapeError(f"needs at least {m.count} item{'s' * (m.count != 1)}")
            elif isinstance(m, OneOf) and value not in m.values:
                raise ShapeError(f"expected one of {list(m.values)}, not {_short(value)}")
        return value

    def schema(self, defs: dict[str, Any]) -> dict[str, Any]:
        out = dict(self.inner.schema(defs))
        for m in self.meta:
            if isinstance(m, Range):
                if m.minimum is not None:
                    out["minimum"] = _number(m.minimum)
                if m.maximum is not None:
                    out["maximum"] = _number(m.maximum)
            elif isinstance(m, Pattern):
                out["pattern"] = m.regex
            elif isinstance(m, MinItems):
                out["minItems"] = m.count
            elif isinstance(m, OneOf):
                out["enum"] = list(m.values)
            elif isinstance(m, Doc):
                out["description"] = m.text
        return out


def _number(x: float) -> float | int:
    return int(x) if float(x).is_integer() else x


def _short(x: Any) -> str:
    text = repr(x)
    return text if len(text) <= 40 else text[:37] + "..."


def _docstring(cls: type) -> str | None:
    doc = cls.__doc__
    if not doc or doc.startswith(f"{cls.__name__}("):  # dataclass's generated signature
        return None
    return " ".join(doc.split())


_records: dict[type, _Record] = {}


def _node(tp: Any) -> _Node:
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is Annotated:
        meta = tp.__metadata__
        if any(m is AS_OBJECT for m in meta):
            (pair,) = typing.get_args(args[0])[:1]
            key, value = typing.get_args(pair)
            inner: _Node = _Object(_node(key), _node(value))
        else:
            inner = _node(args[0])
        rest = tuple(m for m in meta if m is not AS_OBJECT)
        return _Constrained(inner, rest) if rest else inner
    if tp in _NAMES:
        return _Scalars((_NAMES[tp],))
    if origin in (types.UnionType, typing.Union):
        if all(a in _NAMES for a in args):
            return _Scalars(tuple(_NAMES[a] for a in args))
        others = [a for a in args if a is not type(None)]
        if len(others) == 1 and len(args) == 2:
            return _Optional(_node(others[0]))
        raise TypeError(f"unsupported union {tp}")
    if origin is Literal:
        return _Literal(args)
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return _Array(_node(args[0]))
        return _Fixed(tuple(_node(a) for a in args))
    if origin in (Sequence, typing.Sequence):
        return _Array(_node(args[0]))
    if origin is frozenset:
        return _Array(_node(args[0]), written_sorted=True)
    if isinstance(tp, type) and is_dataclass(tp):
        if tp not in _records:
            record = _records[tp] = _Record(tp)
            hints = typing.get_type_hints(tp, include_extras=True)
            record.fields = [(f.name, _node(hints[f.name])) for f in fields(tp)]
            record.names = frozenset(name for name, _ in record.fields)
            record.defaults = {
                f.name: f.default
                for f in fields(tp)
                if f.metadata.get(_OPTIONAL) and f.default is not MISSING
            }
            record.required = record.names - record.defaults.keys()
        return _records[tp]
    raise TypeError(f"no JSON form for {tp!r}")


@cache
def _root(cls: type) -> _Node:
    return _node(cls)


# --- the API -----------------------------------------------------------------------------------------------


def encode(value: Any) -> Any:
    """`value` (an instance of a dataclass described here) as JSON data: dicts, lists and scalars."""
    return _root(type(value)).encode(value)


def decode(cls: type, data: Any) -> Any:
    """An instance of `cls` from JSON data, strictly typed; ShapeError (with its `path`) otherwise."""
    return _root(cls).decode(data)


def json_schema(cls: type, **top: Any) -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of `cls`'s JSON form; `top` adds keywords ($id, title, ...) at the top.
    `cls` is described at the top level, every other dataclass in `$defs` under its class name."""
    defs: dict[str, Any] = {}
    _root(cls).schema(defs)
    body = defs.pop(cls.__name__)
    out = {"$schema": SCHEMA_DIALECT, **top, **body}
    if defs:
        out["$defs"] = dict(sorted(defs.items()))
    return out


def strict_validator(schema: dict[str, Any]) -> Any:
    """A jsonschema Draft 2020-12 validator of `schema` with decode's JSON types: an "integer" is a JSON
    integer (never 2.0 or a boolean), a "number" is finite (Python's json reads NaN and Infinity)."""
    import jsonschema

    def integer(_: Any, x: Any) -> bool:
        return isinstance(x, int) and not isinstance(x, bool)

    def number(_: Any, x: Any) -> bool:
        return integer(_, x) or (isinstance(x, float) and math.isfinite(x))

    base = jsonschema.Draft202012Validator
    checker = base.TYPE_CHECKER.redefine_many({"integer": integer, "number": number})
    return jsonschema.validators.extend(base, type_checker=checker)(schema)


def first_violation(schema: dict[str, Any], data: Any) -> tuple[str, str] | None:
    """(message, JSON path such as "$.tasks[0].seed") of the most relevant way `data` breaks `schema` under
    `strict_validator`, or None when it matches."""
    import jsonschema

    validator = strict_validator(schema)
    errors = sorted(validator.iter_errors(data), key=lambda e: (list(map(str, e.absolute_path)), e.message))
    if not errors:
        return None
    best = jsonschema.exceptions.best_match(errors) or errors[0]
    return best.message, "$" + "".join(
        f"[{p}]" if isinstance(p, int) else f".{p}" for p in best.absolute_path
    )


def loads(text: str) -> Any:
    """`json.loads`, refusing an object that writes a key twice: JSON leaves which value counts to the reader
    (Python's keeps the last, silently). ShapeError at the JSON path of the first such object (by where it
    starts), naming the key; json's own errors (JSONDecodeError, RecursionError, ValueError) as they are."""
    repeats: list[_Repeats] = []

    def pairs_hook(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        obj = dict(pairs)
        if len(obj) == len(pairs):
            return obj
        repeated = _Repeats(obj, _first_repeated(pairs))
        repeats.append(repeated)
        return repeated

    data = json.loads(text, object_pairs_hook=pairs_hook)
    if repeats:
        parts, key = _find_repeats(data)
        error = ShapeError(f"the key {key!r} is written twice (JSON readers differ on which one counts)")
        error._parts = list(reversed(parts))
        raise error
    return data


class _Repeats(dict):  # type: ignore[type-arg]
    """An object read with a key written more than once; `repeated` is the first such key."""

    def __init__(self, items: dict[str, Any], repeated: str):
        super().__init__(items)
        self.repeated = repeated


def _first_repeated(pairs: list[tuple[str, Any]]) -> str:
    seen: set[str] = set()
    for key, _ in pairs:
        if key in seen:
            return key
        seen.add(key)
    raise AssertionError("no key is repeated")


def _find_repeats(data: Any) -> tuple[tuple[str | int, ...], str]:
    """(the path parts, the key) of the first `_Repeats` object in `data`, depth first in document order
    (iterative: as deep as json reads)."""
    stack: list[tuple[Any, tuple[str | int, ...]]] = [(data, ())]
    while stack:
        node, parts = stack.pop()
        if isinstance(node, _Repeats):
            return parts, node.repeated
        if isinstance(node, dict):
            children: list[tuple[str | int, Any]] = list(node.items())
        elif isinstance(node, list):
            children = list(enumerate(node))
        else:
            continue
        stack.extend((value, (*parts, key)) for key, value in reversed(children))
    raise AssertionError("no object with a repeated key")


def schema_text(schema: dict[str, Any]) -> str:
    """A schema as a shipped schema file holds it: two-space indent, newline at the end."""
    return json.dumps(schema, indent=2, ensure_ascii=False) + "\n"
