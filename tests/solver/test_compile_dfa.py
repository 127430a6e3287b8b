"""The plan's DFA is the one `agclc dfa` prints: same alphabet (the declared propositions, in order)."""

import json
from pathlib import Path

import pytest

from agcl_dsl.frontend import load_model
from agcl_dsl.ltlf.construct import to_dfa
from agcl_dsl.plan import plan_to_json
from solver.compile import compile_path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("name", ["tree_and_rock.agcl", "pogo_stick.agcl"])
def test_plan_dfa_uses_the_declared_propositions(name):
    model = load_model(EXAMPLES / name)
    atoms = tuple(p.name for p in model.propositions)
    plan = compile_path(EXAMPLES / name, backend="highs")
    assert plan.dfa.atoms == atoms
    assert plan_to_json(plan)["dfa"] == json.loads(json.dumps(to_dfa(model.objective, atoms).to_json()))
