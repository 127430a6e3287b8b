"""The one reader of typed JSON documents (`agcl_dsl.documents`): every fault of the file is the kind's error,
located in the file, with the kind's code for it; plan.json's kind gives E201/E202/E203."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from agcl_dsl import typedjson
from agcl_dsl.diagnostics import UserError
from agcl_dsl.documents import DocumentKind, read_document
from agcl_dsl.plan.io import PLAN


class ToyError(UserError):
    default_code = "E300"

    def __init__(self, message: str, path: str = "$", *, code: str | None = None):
        super().__init__(message, code=code, path=path)


@dataclass(frozen=True, slots=True)
class Toy:
    n: int


def _toy(data: object) -> Toy:
    try:
        return typedjson.decode(Toy, data)
    except typedjson.ShapeError as e:
        raise ToyError(e.message, e.path) from None


TOY = DocumentKind("the toy", "a toy", _toy, ToyError, unreadable_code="E201", not_json_code="E202")

FAULTS = [
    (b"{ not json", "E202", "not JSON: Expecting property name enclosed in double quotes at line 1 column 3"),
    (b"\xff\xfe", "E201", "cannot read the toy ("),
    (b"[" * 100_000, "E202", "nested too deeply to be a toy"),
    (b'{"n": ' + b"1" * 5000 + b"}", "E202", "not JSON that can be read: "),
    (b'{"n": 1, "n": 2}', "E300", "$: the key 'n' is written twice"),
    (b'{"n": "one"}', "E300", "$.n: "),
]
IDS = ["not-json", "not-utf8", "too-deep", "huge-integer", "key-twice", "wrong-type"]


@pytest.mark.parametrize(("text", "code", "message"), FAULTS, ids=IDS)
def test_every_fault_is_the_kinds_error_in_the_file(tmp_path, text, code, message):
    path = tmp_path / "toy.json"
    path.write_bytes(text)
    with pytest.raises(ToyError) as info:
        read_document(path, TOY)
    assert info.value.code == code and str(info.value).startswith(f"{path}: ")
    assert message in str(info.value)


def test_a_good_document_is_decoded_and_a_missing_one_is_unreadable(tmp_path):
    (tmp_path / "toy.json").write_text('{"n": 3}', encoding="utf-8")
    assert read_document(tmp_path / "toy.json", TOY) == Toy(3)
    with pytest.raises(ToyError, match=r"cannot read the toy \(\[Errno 2\]") as info:
        read_document(tmp_path / "missing.json", TOY)
    assert info.value.code == "E201"


@pytest.mark.parametrize(("text", "code"), [(b"\xff", "E201"), (b"{", "E202"), (b'{"a": 1, "a": 2}', "E203")])
def test_the_plan_reader_is_this_reader(tmp_path, text, code):
    path = tmp_path / "plan.json"
    path.write_bytes(text)
    with pytest.raises(PLAN.error) as info:
        read_document(path, PLAN)
    assert info.value.code == code and str(info.value).startswith(f"{path}: ")
