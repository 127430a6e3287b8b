"""results.json's JSON Schema: generated from the models, shipped as generated (where the package data puts
it), stating the models' bounds, and in step with the records the run writes from (a real run's document is
checked against it in test_cli.py)."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import jsonschema

from runtime.dqn import DQNConfig
from runtime.results_model import RESULTS_VERSION, TaskRow
from runtime.results_schema import SCHEMA_FILE, generated_schema, results_schema, schema_text
from runtime.train import SourceUse, TaskResult

ROOT = Path(__file__).resolve().parents[2]


def test_the_shipped_file_is_the_generated_schema():
    assert SCHEMA_FILE.read_text(encoding="utf-8") == schema_text(), "stale: run `make schema`"
    assert results_schema() == generated_schema()  # the file the package reads is that one


def test_the_module_prints_the_schema():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run(
        [sys.executable, "-m", "runtime.results_schema"], cwd=ROOT, env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout == schema_text()


def test_the_schema_states_the_models_bounds():
    schema = generated_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema["properties"]["schema"] == {"const": RESULTS_VERSION}
    task = schema["$defs"]["TaskRow"]["properties"]
    assert task["final_success"] == {"type": "number", "minimum": 0, "maximum": 1}
    assert task["threshold_interactions"]["type"] == ["integer", "null"]
    assert task["stop_reason"]["enum"] == ["threshold", "plateau", "budget"]
    assert task["handoff"]["anyOf"] == [{"enum": ["transferred", "dropped", "replaced"]}, {"type": "null"}]
    assert schema["$defs"]["RunInfo"]["properties"]["workers"] == {"type": "integer", "minimum": 1}
    optional = {"Results": {"repairs"}}  # absent from a run without repairs (and from older files)
    for name, body in [("Results", schema), *schema["$defs"].items()]:
        assert body["additionalProperties"] is False, name
        assert body["required"] == sorted(set(body["properties"]) - optional.get(name, set())), name


def test_the_records_the_run_writes_from_are_the_schemas():
    defs = generated_schema()["$defs"]
    assert list(defs["DQNConfig"]["properties"]) == [f.name for f in dataclasses.fields(DQNConfig)]
    assert list(defs["SourceUse"]["properties"]) == [f.name for f in dataclasses.fields(SourceUse)]
    result = [f.name for f in dataclasses.fields(TaskResult) if f.name != "curve"]
    assert [f.name for f in dataclasses.fields(TaskRow)] == [*result, "stage", "offset", "handoff"]
