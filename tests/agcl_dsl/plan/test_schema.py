"""The plan's JSON Schema: generated from the models, shipped as generated, and accepting every plan the
compiler writes for the shipped examples (the loader reads each back to the same bytes)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from agcl_dsl.learners import KNOWN_ALGORITHMS
from agcl_dsl.plan import PLAN_VERSION, plan_from_json, plan_text, plan_to_json
from agcl_dsl.plan.schema import SCHEMA_FILE, plan_schema, schema_text, validate_schema

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = sorted((ROOT / "examples").glob("*.agcl")) + sorted((ROOT / "examples" / "ladder").glob("*.agcl"))


def test_the_shipped_file_is_the_generated_schema():
    assert SCHEMA_FILE.read_text(encoding="utf-8") == schema_text(), "stale: run `make schema`"


def test_the_module_prints_the_schema():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run(
        [sys.executable, "-m", "agcl_dsl.plan.schema"], cwd=ROOT, env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout == schema_text()


# fields left out of plan.json at their default (older plans read the same, and keep their bytes)
OPTIONAL = {
    "PlanCurriculum": ["scale"],
    "Plan": ["auto"],
    "PlanTraining": ["shaping"],
    "PlanAuto": ["unavailable"],
    "Vertex": ["predicted_interactions", "repairs"],
}


def test_the_schema_states_the_models_bounds():
    schema = plan_schema()
    assert schema["properties"]["version"] == {"const": PLAN_VERSION}
    training = schema["$defs"]["PlanTraining"]
    assert training["properties"]["algorithm"]["enum"] == list(KNOWN_ALGORITHMS)
    assert training["properties"]["source_budget"]["type"] == ["integer", "null"]
    assert schema["$defs"]["DFA"]["properties"]["num_states"] == {
        "type": "integer",
        "minimum": 1,
        "maximum": 10**6,
    }
    for name, body in [("Plan", schema), *schema["$defs"].items()]:
        assert body["additionalProperties"] is False, name
        optional = sorted(k for k, v in body["properties"].items() if "default" in v)
        assert body["required"] == sorted(set(body["properties"]) - set(optional)), name
        assert optional == OPTIONAL.get(name, []), name
    assert schema["$defs"]["PlanCurriculum"]["properties"]["scale"]["default"] == "linear"


@pytest.mark.parametrize("source", EXAMPLES, ids=[f"{p.parent.name}/{p.name}" for p in EXAMPLES])
def test_every_example_plan_matches_the_schema_and_reads_back(source):
    from solver.compile import compile_path

    plan = compile_path(source, seed=0)
    data = json.loads(plan_text(plan))
    validate_schema(data)
    assert plan_from_json(data) == plan
    assert plan_to_json(plan_from_json(data)) == data
