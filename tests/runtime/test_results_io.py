"""Reading results.json: what cannot be read, is not JSON or has another version is a ResultsError (E304)
naming the file; documents of the wrong shape are tested on a real run's results.json in test_cli.py."""

from __future__ import annotations

import json

import pytest

from runtime.results_io import ResultsError, load_results, results_from_json


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (b"{ not json", "not JSON: Expecting property name enclosed in double quotes at line 1 column 3"),
        (b"\xff\xfe", "cannot read the results"),
        (b"[" * 100_000, "nested too deeply to be a results document"),
        (b"[]", "expected object, not array"),
        (json.dumps({"schema": "agcl-results/9"}).encode(), "unsupported results version 'agcl-results/9'"),
        (b'{"target": {"reached": true, "reached": false}}', "$.target: the key 'reached' is written twice"),
    ],
    ids=["not-json", "not-utf8", "too-deep", "not-an-object", "version", "key-twice"],
)
def test_unusable_files_are_refused_naming_the_file(tmp_path, text, message):
    path = tmp_path / "results.json"
    path.write_bytes(text)
    with pytest.raises(ResultsError) as info:
        load_results(path)
    assert info.value.code == "E304" and str(info.value).startswith(f"{path}: ")
    assert message in str(info.value)


def test_a_missing_file_is_refused_and_data_without_a_file_names_its_path(tmp_path):
    with pytest.raises(ResultsError, match=r"cannot read the results \(\[Errno 2\]"):
        load_results(tmp_path / "nothing.json")
    with pytest.raises(ResultsError) as info:
        results_from_json({"schema": "agcl-results/1"})
    assert str(info.value) == "$: missing key 'curriculum_interactions'"
